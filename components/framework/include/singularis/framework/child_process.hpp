// Child processes and the private directory they report into: the operating-system pieces of the
// process supervisor (supervisor.hpp), usable on their own (a recorder started beside a
// deployment).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace singularis::framework {

// "exit status 3", "killed by signal 9 (Killed)": a waitpid() status in words.
std::string describeExit(int wait_status);

// One child process: fork() + execv(), never outliving this process (PR_SET_PDEATHSIG: SIGTERM
// when the parent dies), polled without blocking. Destroying a ChildProcess that still runs kills
// it (SIGKILL) and reaps it, so that no path leaves a process behind.
class ChildProcess {
 public:
  ChildProcess() = default;
  // Starts `executable` with `args` (args[0] is the child's argv[0]; the environment is
  // inherited). Throws std::runtime_error when fork() fails. If exec fails, the child prints
  // "<exec_error>: <strerror>" on stderr and exits with status 127.
  static ChildProcess start(const std::string& executable, std::vector<std::string> args,
                            const std::string& exec_error);
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  // Started and not yet reaped.
  bool running() const { return pid_ > 0 && !ended_; }
  // Reaps the child if it has ended (never blocks); returns running().
  bool poll();
  // Waits up to `timeout_s` seconds for it to end; returns whether it has.
  bool waitFor(double timeout_s);
  // Sends `sig` if it is running.
  void signal(int sig) const;
  // Its waitpid() status, once it has ended; exited with status 0.
  int waitStatus() const { return status_; }
  bool succeeded() const;

 private:
  pid_t pid_ = -1;
  bool ended_ = false;
  int status_ = 0;
};

// A directory of this process's own (mkdtemp: mode 0700 under $TMPDIR, else /tmp), removed with
// everything in it when destroyed. It holds a lock file (".lock", flock held while the directory
// lives), so that a directory left by a process killed with SIGKILL is known to be stale: creating
// one removes the stale directories of the same prefix that this user owns (whose lock nobody holds
// and is older than 5 s; a directory without a lock file is left alone).
class TemporaryDirectory {
 public:
  // `prefix`: the directory's name before the random part ("singularis-deploy"). Throws
  // std::runtime_error naming the reason if it cannot be created.
  explicit TemporaryDirectory(const std::string& prefix);
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int lock_fd_ = -1;
};

}  // namespace singularis::framework
