#include "singularis/framework/child_process.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace singularis::framework {

std::string describeExit(int st) {
  if (WIFEXITED(st)) return "exit status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st))
    return "killed by signal " + std::to_string(WTERMSIG(st)) + " (" + strsignal(WTERMSIG(st)) + ")";
  return "status " + std::to_string(st);
}

ChildProcess ChildProcess::start(const std::string& executable, std::vector<std::string> args,
                                 const std::string& exec_error) {
  // Everything the child needs is prepared before fork(): it only calls async-signal-safe functions.
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string message_head = exec_error + ": ";
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the parent
    if (getppid() != parent) _exit(1);  // it died before prctl
    execv(executable.c_str(), argv.data());
    const char* why = strerror(errno);
    [[maybe_unused]] ssize_t n = write(STDERR_FILENO, message_head.data(), message_head.size());
    n = write(STDERR_FILENO, why, strlen(why));
    n = write(STDERR_FILENO, "\n", 1);
    _exit(127);
  }
  ChildProcess c;
  c.pid_ = pid;
  return c;
}

ChildProcess::~ChildProcess() {
  if (running()) {
    ::kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
  }
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(other.pid_), ended_(other.ended_), status_(other.status_) {
  other.pid_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    if (running()) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
    }
    pid_ = other.pid_;
    ended_ = other.ended_;
    status_ = other.status_;
    other.pid_ = -1;
  }
  return *this;
}

bool ChildProcess::poll() {
  if (!running()) return false;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    ended_ = true;
    status_ = st;
  }
  return running();
}

bool ChildProcess::waitFor(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (poll()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void ChildProcess::signal(int sig) const {
  if (running()) ::kill(pid_, sig);
}

bool ChildProcess::succeeded() const {
  return pid_ > 0 && ended_ && WIFEXITED(status_) && WEXITSTATUS(status_) == 0;
}

namespace {

// Removes `base`/PREFIX-* directories of this user whose ".lock" is older than 5 s and unlocked.
void removeStaleDirectories(const std::string& base, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::time_t settled = std::time(nullptr) - 5;
  for (const fs::directory_entry& e : fs::directory_iterator(base, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix + "-", 0) != 0 || name.size() != prefix.size() + 7) continue;
    struct stat st {};
    const std::string lock = e.path().string() + "/.lock";
    if (::lstat(e.path().c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != ::geteuid()) continue;
    if (::stat(lock.c_str(), &st) != 0 || st.st_mtime > settled) continue;
    const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (free) fs::remove_all(e.path(), ec);
    ::close(fd);
  }
}

}  // namespace

TemporaryDirectory::TemporaryDirectory(const std::string& prefix) {
  const char* env = std::getenv("TMPDIR");
  const std::string base = env != nullptr && *env != '\0' ? env : "/tmp";
  removeStaleDirectories(base, prefix);
  std::string tmpl = base + "/" + prefix + "-XXXXXX";
  if (mkdtemp(tmpl.data()) == nullptr)
    throw std::runtime_error("cannot create a temporary directory '" + tmpl + "': " + strerror(errno));
  path_ = tmpl;
  const std::string lock = path_ + "/.lock";
  lock_fd_ = ::open(lock.c_str(), O_CREAT | O_RDONLY | O_CLOEXEC, 0600);
  if (lock_fd_ >= 0 && ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
  }
}

TemporaryDirectory::~TemporaryDirectory() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

}  // namespace singularis::framework
