// The process supervisor: runs the processes of a deployment as child processes, watches them,
// stops them, and gathers what each one reports.
//
//   Supervisor s;                                        // makes its private directory
//   for (const ProcessSpec& p : deployment.processes)
//     s.start(p.name, "/proc/self/exe", {"singularis", "deploy", file, "--process", p.name,
//                                        "--report-out", s.reportFile(p.name)});
//   s.wait();                                            // until every process has ended
//   SupervisorResult r = s.result();                     // statuses, merged reports, failures
//
// The policy, applied while wait() runs:
//   * a process that ends with a non-zero status or by a signal is a failure ("process 'x' failed
//     (killed by signal 9 (Killed))", followed by the reason its report gives, if any) and every
//     other process is sent SIGTERM (and SIGCONT, so that a stopped one receives it); a process
//     that ends non-zero because of another process (its report's reason starts "process 'y'")
//     is not a failure of its own: if it is the first news, the failure is the one its reason
//     blames (reasons nest as processes relay each other's findings: "process 'z' failed: process
//     'y' was not heard from ..." blames y), in its words ("process 'y' failed: it was not heard
//     from for 60 ms (...) (found by process 'z', reported by process 'x', which then stopped:
//     exit status 1)"), replaced by y's own account if y then ends with one;
//   * fail(process, why) records a failure found otherwise (a monitor of liveliness or deadlines)
//     and stops the others the same way;
//   * requestStop() (or options.cancelled returning true, e.g. after SIGINT) sends SIGTERM to every
//     process: not a failure;
//   * after one process has ended cleanly, the others get options.follow_timeout to end (they hear
//     of it over DDS) before they are sent SIGTERM;
//   * a process still running options.stop_timeout after SIGTERM is killed (SIGKILL) and that is a
//     failure ("process 'x' did not stop within 10 s of SIGTERM: killed");
//   * once a process has ended, the shared-memory files Fast DDS left for it in /dev/shm are
//     removed (removeShmOfDeadProcess, shm_cleanup.hpp; options.shm_dir).
// Each child writes its report (writeProcessReport) to reportFile(its name) in the private
// directory; result() reads and merges them and adds a failure for every component that ended in
// Error. The directory and whatever is in it are removed when the Supervisor is destroyed; so is
// every child still running (SIGKILL).
#pragma once

#include "singularis/framework/child_process.hpp"
#include "singularis/framework/runtime.hpp"

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace singularis::framework {

struct SupervisorOptions {
  double follow_timeout = 15.0;  // s the others get after one process ended cleanly
  double stop_timeout = 10.0;    // s from SIGTERM to SIGKILL
  double poll_period = 0.01;     // s between two looks at the children
  // Polled by wait(): true asks for a stop (requestStop()).
  std::function<bool()> cancelled;
  // Prefix of the line a child prints when it cannot be executed.
  std::string program = "singularis deploy";
  // Where Fast DDS keeps its shared-memory files; empty: no clean-up.
  std::string shm_dir = "/dev/shm";
};

struct ProcessOutcome {
  std::string name;
  int wait_status = 0;  // waitpid() status (describeExit())
  bool has_report = false;
  // The reason its report gives ("finished", "stopped by SIGTERM", ...), or why there is none:
  // "no report (killed by signal 9 (Killed))", "unreadable report (...)".
  std::string reason;
  // The shared-memory files it left, removed after it ended (shm_cleanup.hpp).
  std::vector<std::string> shm_removed;
  // The switch and load requests it refused (Runtime::refusedRequests), from its report.
  std::vector<RefusedRequest> refused;
};

struct SupervisorResult {
  std::vector<ProcessOutcome> processes;    // in start order
  std::vector<ComponentReport> components;  // every report, merged in start order
  // The failures in the order they were found: processes that failed (ended badly, were killed
  // after the stop timeout, or were declared failed with fail()), then components in Error.
  std::vector<std::string> failures;
  bool stop_requested = false;  // requestStop() or options.cancelled
  bool ok() const { return failures.empty(); }
  const ProcessOutcome* find(const std::string& process) const;
  // One line per process: "  NAME: REASON\n".
  std::string formatReasons() const;
};

class Supervisor {
 public:
  explicit Supervisor(SupervisorOptions options = {});
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // The private directory (for the reports, and for files the caller wants removed at the end).
  const std::string& directory() const { return dir_.path(); }
  // Where process `name` must write its report.
  std::string reportFile(const std::string& name) const;

  // Starts process `name`: `executable` with `args` (args[0] is its argv[0]). Throws
  // std::runtime_error if fork() fails or the name is already used.
  void start(const std::string& name, const std::string& executable, std::vector<std::string> args);
  pid_t pid(const std::string& name) const;  // -1 if unknown

  enum class WaitResult { kEnded, kTimeout };
  // Applies the policy above until every process has ended (kEnded) or `timeout_s` has passed
  // (kTimeout; negative: no timeout).
  WaitResult wait(double timeout_s = -1.0);
  // Sends SIGTERM to every running process; SIGKILL follows after stop_timeout (in wait()).
  void requestStop();
  // Records that process `name` failed because of `why` and stops the others.
  void fail(const std::string& name, const std::string& why);
  bool anyRunning() const;

  // After wait() returned kEnded: each process's status and reason, the merged reports and the
  // failures. Removes the report files.
  SupervisorResult result();

 private:
  struct Child {
    std::string name;
    ChildProcess process;
    bool killed = false;  // by the stop timeout (already a failure)
    std::chrono::system_clock::time_point started;
    std::vector<std::string> shm_removed;
  };
  void ended(Child& c);
  void stopAll(std::chrono::steady_clock::time_point now);
  std::string reportedReason(const std::string& name) const;

  SupervisorOptions options_;
  TemporaryDirectory dir_;
  std::vector<Child> children_;
  std::vector<std::string> failures_;
  // The process the headline (failures_.front()) names when it came from another process's report
  // (a follower found it first); "" once the process's own account replaced it.
  std::vector<std::string> culprits_;
  bool stopping_ = false, stop_requested_ = false, any_ended_ = false, killed_ = false;
  std::chrono::steady_clock::time_point stop_sent_{}, first_end_{};
};

// The child's side: writes a process's report and the reason it ended (JSON, written to a
// temporary file then renamed, so that a reader never sees half of it). Throws std::runtime_error
// if the file cannot be written.
void writeProcessReport(const std::string& path, const std::vector<ComponentReport>& report,
                        const std::string& reason, const std::vector<RefusedRequest>& refused = {});

struct ProcessReport {
  std::string reason;
  std::vector<ComponentReport> components;
  std::vector<RefusedRequest> refused;
};
// Reads what writeProcessReport wrote. Throws std::runtime_error: the file cannot be read, or
// what is wrong with its content.
ProcessReport readProcessReport(const std::string& path);

}  // namespace singularis::framework
