#include "singularis/framework/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace singularis::framework {
namespace {

namespace fs = std::filesystem;

std::string kindOfMode(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string named(const std::string& what, const std::string& path) {
  return (what.empty() ? std::string() : what + " ") + "'" + path + "'";
}

[[noreturn]] void refuse(const std::string& what, const std::string& path, const std::string& why) {
  throw OutputFileError(named(what, path) + ": " + why);
}

constexpr const char* kOnlyRegular = " (an output is written only to a regular file)";

// The file that writing `path` writes: `path`, or where its symlinks lead (at most 8 of them).
std::string resolve(const std::string& path, const std::string& what, int depth) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
  if (depth >= 8) refuse(what, path, "a chain of more than 8 symlinks");
  std::error_code ec;
  fs::path to = fs::read_symlink(path, ec);
  if (ec) refuse(what, path, "a symlink that cannot be read (" + ec.message() + ")");
  if (to.is_relative()) to = fs::absolute(path).parent_path() / to;
  return resolve(to.lexically_normal().string(), what, depth + 1);
}

}  // namespace

std::string nonRegularKind(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";
  if (!S_ISLNK(st.st_mode)) return kindOfMode(st.st_mode);
  if (::stat(path.c_str(), &st) != 0) return "";  // a symlink to a name not taken
  const std::string kind = kindOfMode(st.st_mode);
  return kind.empty() ? "" : "a symlink to " + kind;
}

std::string checkOutputFile(const std::string& path, const std::string& what) {
  if (path.empty()) throw OutputFileError((what.empty() ? std::string("output") : what) + ": expected a file name");
  if (const std::string kind = nonRegularKind(path); !kind.empty()) refuse(what, path, "is " + kind + kOnlyRegular);
  const std::string target = resolve(path, what, 0);
  std::error_code ec;
  const fs::path dir = fs::absolute(target, ec).parent_path();
  if (!fs::is_directory(dir, ec))
    refuse(what, path, "the directory " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    refuse(what, path, "cannot write in " + dir.string() + " (" + std::strerror(errno) + ")");
  if (::access(target.c_str(), F_OK) == 0 && ::access(target.c_str(), W_OK) != 0)
    refuse(what, path, std::string("cannot be written (") + std::strerror(errno) + ")");
  return target;
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  AtomicOutputFile out(path);
  std::size_t done = 0;
  while (done < text.size()) {
    const std::size_t n = std::fwrite(text.data() + done, 1, text.size() - done, out.stream());
    if (n == 0) break;  // commit() reports the stream's error
    done += n;
  }
  out.commit();
}

AtomicOutputFile::AtomicOutputFile(const std::string& path, const std::string& what)
    : path_(path), what_(what), target_(checkOutputFile(path, what)) {
  std::string tmp = target_ + ".partial-XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  tmp_ = tmp;
  // mkstemp makes the file 0600; give it the permissions a plain create would.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0 || (file_ = ::fdopen(fd, "w")) == nullptr) {
    const int err = errno;
    ::close(fd);
    std::remove(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err));
  }
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !tmp_.empty()) std::remove(tmp_.c_str());
}

void AtomicOutputFile::commit() {
  const bool write_ok = std::fflush(file_) == 0 && std::ferror(file_) == 0;
  const int write_err = errno;
  const bool close_ok = std::fclose(file_) == 0;
  const int close_err = errno;
  file_ = nullptr;
  const auto fail = [&](const std::string& why) {
    std::remove(tmp_.c_str());
    throw std::runtime_error("cannot write '" + path_ + "': " + why);
  };
  if (!write_ok) fail(std::string("write: ") + std::strerror(write_err));
  if (!close_ok) fail(std::string("close: ") + std::strerror(close_err));
  // The name may have been replaced by something else while the file was written.
  if (const std::string kind = nonRegularKind(target_); !kind.empty()) {
    std::remove(tmp_.c_str());
    refuse(what_, path_, "became " + kind + " while it was written" + kOnlyRegular + "; nothing written");
  }
  if (std::rename(tmp_.c_str(), target_.c_str()) != 0) fail(std::strerror(errno));
  committed_ = true;
}

int openOutputFileInPlace(const std::string& path, const std::string& what) {
  const std::string target = checkOutputFile(path, what);
  // Not truncated, not blocking on a FIFO, not becoming a terminal, not through a symlink put
  // there since the check; truncated once fstat says it is a regular file.
  const int fd = ::open(target.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_NOCTTY | O_NONBLOCK | O_NOFOLLOW, 0666);
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    refuse(what, path, "is " + kindOfMode(st.st_mode) + kOnlyRegular);
  }
  if (::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 || ::ftruncate(fd, 0) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err));
  }
  return fd;
}

}  // namespace singularis::framework
