// singularis deploy: runs a deployment.
//
// Without --process, the supervisor (singularis/framework/supervisor.hpp): validates the file,
// starts every process the file declares as an operating-system process of its own (this program
// again, with --process NAME), stops the others when one fails or dies, and at the end prints one
// monitoring table for every component of every process and, when a component declares the run's
// result file (ParameterRole::kResultFile), the metrics table of what it wrote. With --process
// NAME, one process of the deployment in this process (how a deployment spans machines: the same
// file on each host, DDS discovery joins them).
//
// --metrics FILE sets the run's result file on whichever component declares it; --set
// COMPONENT.PARAM=VALUE (repeatable) sets any parameter; both are checked like the file's <param>
// before anything starts.
//
// --strict-scheduling makes a <scheduling> the machine refuses an error that stops the process
// (default: a warning naming the process or component, what was asked and why it was refused).
//
// Exit status: 0 when every process ended cleanly within every <budget>; 1 when a component or a
// process failed (the message names it); 2 for a bad command line or a deployment that does not
// validate (nothing was started); 3 (kBudgetExceededExit) when the run ended cleanly but exceeded
// a budget (a warning names the budget, the measured value and the limit).
#include "args.hpp"
#include "recording.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "middleware_fault.hpp"
#include "output_path.hpp"
#include "report.hpp"

#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/budget.hpp"
#include "singularis/framework/child_process.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/parameter_override.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/framework/shm_cleanup.hpp"
#include "singularis/framework/security.hpp"
#include "singularis/framework/supervisor.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

namespace singularis::cli {
namespace {
namespace fw = singularis::framework;

struct Options {
  std::string file;
  std::optional<std::string> process;
  std::optional<int> domain;
  std::optional<double> duration;
  std::optional<std::string> metrics;     // the run's result file
  std::vector<std::string> sets;          // COMPONENT.PARAM=VALUE, as given
  std::optional<std::string> report_out;  // (internal) the child's report, for the supervisor
  std::optional<std::string> record;      // record every topic to this MCAP file from the first cycle
  std::string record_log_time = "receive";  // the recorder's --log-time
  // Readers outside the deployment that every writer waits for before cycle 0: the recorder of
  // --record (added by the supervisor), and those named here (a bridge started beforehand).
  int extra_readers = 0;
  bool quiet = false;
  bool strict_scheduling = false;
  bool overwrite = false;  // --record and --metrics may replace existing files
};

// The parameters declared as the run's result file, in the whole deployment or in `process`.
std::vector<fw::ParameterRef> resultFiles(const fw::Deployment& d, const fw::ComponentRegistry& registry,
                                          const std::string& process = "") {
  return fw::parametersWithRole(d, registry, fw::ParameterRole::kResultFile, process);
}

// Sets `ref` to `value` (checked like a <param>).
void setParameter(fw::Deployment& d, const fw::ComponentRegistry& registry, const fw::ParameterRef& ref,
                  const std::string& value) {
  fw::applyParameterOverride(d, registry, fw::ParameterOverride{ref.component, ref.parameter, value});
}

std::optional<std::string> readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every budget of the deployment against `report`: exceeded ones as warnings, the others unless
// quiet. Returns `status`, or kBudgetExceededExit if it was 0 and a budget is exceeded.
int checkBudgets(const fw::Deployment& d, const std::vector<fw::ComponentReport>& report, int status, bool quiet) {
  const std::vector<fw::BudgetCheck> checks = fw::checkBudgets(d, report);
  for (const fw::BudgetCheck& c : checks) {
    if (c.checked && c.exceeded)
      std::cerr << "singularis deploy: warning: over budget: " << c.message << "\n";
    else if (!quiet)
      std::cerr << "singularis deploy: " << c.message << "\n";
  }
  return status == 0 && fw::anyExceeded(checks) ? fw::kBudgetExceededExit : status;
}

// ---- one process ----

// Runtime::stop() bounded by the deployment's stop_timeout: a process whose stop does not return
// in time (a component's cleanup, a DDS entity that will not go) says so and exits with a failure
// at once, without its report (the supervisor names it from the exit status and the message).
void stopWithin(fw::Runtime& runtime, const std::string& process, double timeout) {
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::thread watchdog([&] {
    // Above the process's own real-time priority, if it has one: a Fast DDS data-sharing listener
    // that spins after a peer died (Fast DDS 2.9) at the process's FIFO priority must not keep
    // the watchdog from ending the process. (Best effort: without the privilege it keeps the
    // inherited policy.)
    int policy = SCHED_OTHER;
    sched_param sp{};
    if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0 && (policy == SCHED_FIFO || policy == SCHED_RR)) {
      sp.sched_priority = sched_get_priority_max(SCHED_FIFO);
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    std::unique_lock<std::mutex> lock(m);
    if (cv.wait_for(lock, std::chrono::duration<double>(timeout), [&] { return done; })) return;
    std::cerr << "singularis deploy: process '" << process << "' did not stop within " << timeout
              << " s (the deployment's stop_timeout): exiting without cleanup\n";
    fw::removeShmBeforeForcedExit();
    std::_Exit(1);
  });
  runtime.stop();
  {
    std::lock_guard<std::mutex> lock(m);
    done = true;
  }
  cv.notify_one();
  watchdog.join();
}

int runOneProcess(const fw::Deployment& deployment, fw::ComponentRegistry& registry, const Options& o) {
  const std::string& name = *o.process;
  fw::RuntimeOptions ro;
  ro.domain = o.domain;
  ro.duration = o.duration;
  ro.extra_readers = o.extra_readers;
  ro.strict_scheduling = o.strict_scheduling;
  ro.cancelled = [] { return stopSignal() != 0; };
  installStopSignals();
  fw::Runtime runtime(deployment, name, registry, ro);
  std::string reason;
  int status = 0;
  try {
    runtime.start();
  } catch (const fw::RuntimeError& e) {
    std::cerr << "singularis deploy: process '" << name << "' did not start: " << e.what() << "\n";
    if (o.report_out) fw::writeProcessReport(*o.report_out, runtime.report(), e.what());
    return 1;
  }
  setMiddlewareFaultContext(name, "");
  while (true) {
    if (stopSignal() != 0) {
      reason = std::string("stopped by ") + stopSignalName(stopSignal());
      break;
    }
    const fw::Runtime::WaitResult r = runtime.wait(0.05);
    if (r == fw::Runtime::WaitResult::kTimeout) continue;
    // A stop asked for (the supervisor's SIGTERM, sent because of what wait() then also found)
    // comes first: the failure is whoever's the supervisor names, not this process's.
    if (stopSignal() != 0) continue;
    reason = runtime.waitReason();
    if (r == fw::Runtime::WaitResult::kError || r == fw::Runtime::WaitResult::kPeerFailed) status = 1;
    // Let the cycles in flight complete (an observer's last one) before stopping. In realtime at
    // most 0.2 s: the periodic components that have not finished never go quiet.
    if ((r == fw::Runtime::WaitResult::kFinished || r == fw::Runtime::WaitResult::kPeerStopped) && stopSignal() == 0)
      runtime.settle(deployment.time_mode == fw::TimeMode::kLockstep ? 0.1 : 0.05,
                     deployment.time_mode == fw::TimeMode::kLockstep ? 2.0 : 0.2);
    break;
  }
  // A peer that stalled or died holding a shared-memory lock can make Fast DDS end this process
  // while it stops (middleware_fault.hpp): it then still says why it was stopping.
  setMiddlewareFaultContext(name, reason);
  stopWithin(runtime, name, deployment.stop_timeout);
  const std::vector<fw::ComponentReport> report = runtime.report();
  for (const fw::ComponentReport& r : report)
    if (r.state == fw::LifecycleState::kError) {
      status = 1;
      std::cerr << "singularis deploy: process '" << name << "' component '" << r.name << "' (" << r.type
                << ") failed: " << r.error << "\n";
    }
  const std::vector<fw::RefusedRequest> refused = runtime.refusedRequests();
  if (o.report_out) {
    fw::writeProcessReport(*o.report_out, report, reason, refused);
  } else {
    if (const std::string r = fw::formatRefusedRequests(name, refused); !r.empty())
      std::cerr << "singularis deploy: warning: " << r << "\n";
  }
  if (!o.report_out && !o.quiet) {
    std::ostringstream text;
    text << "process '" << name << "': " << reason << "\n" << fw::formatReport(report);
    std::cerr << text.str();
  }
  if (!o.report_out && o.metrics) {
    if (const auto json = readText(*o.metrics)) std::cout << metricsMarkdownTable({nlohmann::ordered_json::parse(*json)});
  }
  // Under a supervisor (--report-out), the supervisor checks the budgets on every process's report.
  if (!o.report_out) status = checkBudgets(deployment, report, status, o.quiet);
  return status;
}

// ---- the supervisor ----

std::string secondsText(double s) {
  std::ostringstream t;
  t.precision(17);
  t << s;
  return t.str();
}

// Attempts at starting a secure deployment whose start stalls (docs/security.md).
constexpr int kSecureStartAttempts = 8;

// Whether a run ended before any component ran a cycle because endpoints did not match or
// processes did not become ready: the start stalled (with DDS Security, a Fast DDS 2.9
// authentication handshake between two participants that never completes: docs/security.md).
bool startStalled(const fw::SupervisorResult& r) {
  if (r.stop_requested || r.failures.empty() || stopSignal() != 0) return false;
  for (const fw::ComponentReport& c : r.components)
    if (c.cycles > 0) return false;
  // A process the supervisor stopped while it was still starting (after another one's stall) gave
  // up its start ("start cancelled"): it followed the stall, which is still one (before, such a
  // follower kept the stalled start from being made again).
  bool any = false;
  for (const fw::ProcessOutcome& p : r.processes) {
    if (p.reason.find("': start cancelled") != std::string::npos) continue;
    // One the supervisor stopped once another's start had failed (no component ran a cycle).
    if (p.reason.rfind("stopped by SIG", 0) == 0) continue;
    if (p.reason.find("matched within") == std::string::npos &&
        p.reason.find("did not start within") == std::string::npos &&
        p.reason.find("did not become ready within") == std::string::npos &&
        p.reason.find("did not see every process ready within") == std::string::npos)
      return false;
    any = true;
  }
  return any;
}

int supervise(const fw::Deployment& deployment, const fw::ComponentRegistry& registry, const Options& o,
              bool* stalled = nullptr) {
  // The run's result: with one component declaring it, the file it writes (--metrics FILE, or a
  // file of the private directory), set in the child that hosts that component.
  const std::vector<fw::ParameterRef> results = resultFiles(deployment, registry);
  fw::SupervisorOptions so;
  // A child gives up stopping after the deployment's stop_timeout by itself (stopWithin); the
  // supervisor kills one that did not even manage that.
  so.stop_timeout = deployment.stop_timeout + 5.0;
  so.cancelled = [] { return stopSignal() != 0; };
  installStopSignals();
  fw::Supervisor supervisor(so);
  std::string result_file;
  if (results.size() == 1) result_file = o.metrics ? *o.metrics : supervisor.directory() + "/result.json";
  // A failed run must not leave an old file behind (checkOutputPath: it is a regular file, if any).
  if (o.metrics) std::remove(o.metrics->c_str());
  const int domain = o.domain ? *o.domain : deployment.domain;

  // The recorder first: every writer of the deployment then waits for its reader (extra_readers),
  // so that cycle 0 is in the file.
  fw::ChildProcess recorder;
  const auto recorder_started = std::chrono::system_clock::now();
  if (o.record) {
    const std::string ready = supervisor.directory() + "/record.ready";
    std::vector<std::string> record_args = {"singularis", "record", "--output", *o.record, "--domain",
                                            std::to_string(domain), "--deployment", o.file, "--ready-file", ready,
                                            "--quiet", "--log-time", o.record_log_time};
    if (o.overwrite) record_args.push_back("--overwrite");
    recorder = fw::ChildProcess::start("/proc/self/exe", record_args, "singularis deploy: cannot start the recorder");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!readText(ready)) {
      if (!recorder.poll())
        throw std::runtime_error("the recorder failed to start (" + fw::describeExit(recorder.waitStatus()) + ")");
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("the recorder did not start within 20 s");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  for (const fw::ProcessSpec& p : deployment.processes) {
    std::vector<std::string> args = {"singularis", "deploy",  o.file, "--process", p.name, "--domain",
                                     std::to_string(domain), "--report-out", supervisor.reportFile(p.name)};
    if (o.duration) args.insert(args.end(), {"--duration", secondsText(*o.duration)});
    for (const std::string& set : o.sets) args.insert(args.end(), {"--set", set});
    if (!result_file.empty() && results.front().process == p.name)
      args.insert(args.end(), {"--set", results.front().component + "." + results.front().parameter + "=" + result_file});
    const int extra = o.extra_readers + (o.record ? 1 : 0);
    if (extra > 0) args.insert(args.end(), {"--extra-readers", std::to_string(extra)});
    if (o.strict_scheduling) args.push_back("--strict-scheduling");
    supervisor.start(p.name, "/proc/self/exe", args);
  }
  if (!o.quiet)
    std::cerr << "singularis deploy: " << deployment.name << ": " << deployment.processes.size() << " process"
              << (deployment.processes.size() == 1 ? "" : "es") << " on domain " << domain << "\n";
  {
    // On a terminal, a line a second from the deployment's status topic (not for a secure
    // deployment: the supervisor has no identity of its own).
    const bool show = progressWanted(o.quiet);
    std::unique_ptr<DeployStatusWatch> watch;
    if (show && !deployment.security.enabled) watch = std::make_unique<DeployStatusWatch>(deployment, domain, std::vector<std::pair<std::string, std::string>>{});
    ProgressLine progress("deploy", show, [&watch](double t) {
      return watch ? watch->text(t) : std::to_string(static_cast<long long>(t)) + " s (secure: no counts)";
    });
    supervisor.wait();
  }

  const fw::SupervisorResult result = supervisor.result();
  if (stalled != nullptr) *stalled = startStalled(result);
  std::vector<std::string> failures = result.failures;
  if (recorder.running()) {
    // Every sample of the run has been sent; the recorder takes what it still holds and completes the file.
    recorder.signal(SIGINT);
    if (!recorder.waitFor(30.0)) {
      recorder.signal(SIGKILL);
      recorder.waitFor(5.0);
      failures.push_back("the recorder did not stop within 30 s: killed (run singularis record --recover " + *o.record +
                         ")");
    } else if (WIFSIGNALED(recorder.waitStatus())) {  // killed: the file is cut wherever it was
      failures.push_back("the recorder failed (" + fw::describeExit(recorder.waitStatus()) +
                         ") (run singularis record --recover " + *o.record + ")");
    } else if (!recorder.succeeded() && failures.empty()) {  // else it failed because the run did
      failures.push_back("the recorder failed (" + fw::describeExit(recorder.waitStatus()) + ")");
    }
    // A recorder that did not end cleanly leaves its shared memory, removed as a supervised child's.
    if (!recorder.running() && !recorder.succeeded()) fw::removeShmOfDeadProcess(recorder.pid(), recorder_started);
  }
  if (!o.quiet)
    std::cerr << "singularis deploy: " << deployment.name << " ended\n"
              << result.formatReasons() << fw::formatReport(result.components);
  int status = failures.empty() ? 0 : 1;
  for (const std::string& f : failures) std::cerr << "singularis deploy: " << f << "\n";
  for (const fw::ProcessOutcome& p : result.processes)
    if (const std::string r = fw::formatRefusedRequests(p.name, p.refused); !r.empty())
      std::cerr << "singularis deploy: warning: " << r << "\n";
  if (!result_file.empty()) {
    if (const auto json = readText(result_file)) {
      std::cout << metricsMarkdownTable({nlohmann::ordered_json::parse(*json)});
    } else if (status == 0 && stopSignal() == 0) {
      std::cerr << "singularis deploy: component '" << results.front().component << "' (" << results.front().type
                << ") wrote no result to its result file (parameter '" << results.front().parameter << "')\n";
      status = 1;
    }
  }
  return checkBudgets(deployment, result.components, status, o.quiet);
}

void checkResultFile(const std::vector<fw::ParameterRef>& results, const Options& o) {
  const std::string where = o.file + (o.process ? " process '" + *o.process + "'" : std::string());
  if (results.empty())
    throw UsageError("--metrics: no component of " + where +
                     " declares the run's result file (a string parameter declared with "
                     "ParameterRole::kResultFile; the robot plugin's metrics component has one)");
  if (results.size() > 1) {
    std::string list;
    for (const fw::ParameterRef& r : results)
      list += (list.empty() ? "" : ", ") + std::string("'") + r.component + "' (" + r.type + ", parameter '" +
              r.parameter + "', process '" + r.process + "')";
    throw UsageError("--metrics: " + std::to_string(results.size()) + " components of " + where +
                     " declare the run's result file, expected one: " + list);
  }
}

// Whether the deployment file has a <security> element, or might (the text is not parsed: a
// mention in a comment only costs a second, described, validation).
// Only a regular file of a deployment's size is read (the validator refuses anything else).
bool mentionsSecurity(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec) || std::filesystem::file_size(file, ec) > (4u << 20) || ec)
    return false;
  std::ifstream in(file, std::ios::binary);
  std::string text(4u << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text.find("<security") != std::string::npos;
}

}  // namespace

int runDeployCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("deploy"));
  if (args.positional().size() != 1)
    throw UsageError("expected one deployment file: singularis deploy FILE.xml [--process NAME] [--domain N] "
                     "[--duration S] [--metrics FILE] [--set COMPONENT.PARAM=VALUE]... [--strict-scheduling]");
  Options o;
  o.file = deploymentFile(args.positional().front());  // a file, or a shipped deployment's name
  if (args.has("process")) o.process = args.get("process");
  o.domain = domainOption(args);
  if (args.has("duration")) {
    // At most a year of run: a mistyped value must not make a run that never ends.
    o.duration = parseNumberIn(args.get("duration"), "duration", 0.0, 365.0 * 86400.0, "seconds", true);
  }
  if (args.has("metrics")) o.metrics = args.get("metrics");
  o.sets = args.getAll("set");
  if (args.has("report-out")) o.report_out = args.get("report-out");
  o.quiet = args.has("quiet");
  o.overwrite = args.has("overwrite");
  o.strict_scheduling = args.has("strict-scheduling");
  if (args.has("record")) {
    if (args.has("process"))
      throw UsageError("--record records the whole deployment from the supervisor; with --process, run "
                       "singularis record -o FILE beside the processes");
    o.record = args.get("record");
  }
  if (args.has("log-time")) {
    if (!args.has("record")) throw UsageError("--log-time is an option of --record");
    o.record_log_time = parseChoice(args.get("log-time"), {"receive", "sim"}, "log-time");
  }
  if (args.has("extra-readers")) {
    o.extra_readers = static_cast<int>(parseInteger(args.get("extra-readers"), "extra-readers", 0, 16, "a count"));
  }

  checkOutputOptions(args, {"metrics", "record", "report-out"});

  fw::ValidateOptions vo;
  vo.domain = o.domain;
  if (mentionsSecurity(o.file)) {
    // With security, the keystore is checked before any plugin is loaded (its signatures say
    // which may be): the deployment is read first with its plugins described, none run.
    fw::ComponentRegistry described;
    fw::ValidateOptions dv = vo;
    dv.plugin_code = fw::ValidateOptions::PluginCode::kNone;
    const fw::ValidationResult d = fw::validateDeployment(o.file, described, dv);
    if (d.ok() && d.deployment.security.enabled) {
      // Every identity this run uses, before anything starts.
      std::vector<fw::SecurityIdentity> ids;
      for (const fw::ProcessSpec& p : d.deployment.processes)
        if (!o.process || p.name == *o.process) ids.push_back(fw::processIdentity(p.name));
      if (o.record) ids.push_back(fw::toolIdentity("recorder"));
      for (const fw::SecurityIdentity& id : ids) {
        try {
          fw::checkKeystore(d.deployment.security.path, id, &d.deployment);
        } catch (const fw::SecurityError& e) {
          std::cerr << d.deployment.security.where.str() << ": error: " << e.what() << "\n";
          return 1;
        }
      }
    }
  }
  fw::ComponentRegistry registry;
  fw::ValidationResult v = fw::validateDeployment(o.file, registry, vo);
  if (!v.ok()) {
    std::cerr << v.diagnostics.format();
    return kUsageExit;
  }
  fw::Deployment& deployment = v.deployment;
  if (o.process && deployment.findProcess(*o.process) == nullptr) {
    std::string names;
    for (const fw::ProcessSpec& p : deployment.processes) names += (names.empty() ? "" : ", ") + p.name;
    throw UsageError("--process: no process '" + *o.process + "' in " + o.file + " (its processes: " + names + ")");
  }
  for (const std::string& set : o.sets) {
    try {
      fw::applyParameterOverride(deployment, registry, fw::parseParameterOverride(set));
    } catch (const fw::OverrideError& e) {
      throw UsageError(std::string("--set ") + e.what());
    }
  }
  if (o.record) checkOutputPath("--record", *o.record, o.overwrite);
  if (o.record_log_time == "sim" && deployment.time_mode != fw::TimeMode::kLockstep)
    throw UsageError("--log-time sim: deployment '" + deployment.name + "' runs in realtime mode, where a sample's "
                     "stamp is wall-clock time; record it with --log-time receive");
  if (o.metrics) {
    checkOutputPath("--metrics", *o.metrics, o.overwrite);
    const std::vector<fw::ParameterRef> results = resultFiles(deployment, registry, o.process.value_or(""));
    checkResultFile(results, o);
    if (o.process) setParameter(deployment, registry, results.front(), *o.metrics);
  }
  // What dead processes left in /dev/shm (a peer killed with SIGKILL: Fast DDS's data-sharing and
  // SHM-transport files) goes at the start and at the exit of every process and of the supervisor
  // (shm_cleanup.hpp), so that a kill in --process mode leaves nothing once another process of the
  // deployment has started or stopped.
  fw::removeStaleShm();
  struct CleanAtExit {
    ~CleanAtExit() { fw::removeStaleShm(); }
  } clean_at_exit;
  if (o.process) return runOneProcess(deployment, registry, o);
  if (!deployment.security.enabled) return supervise(deployment, registry, o);
  // A secure start that stalls is made again with new participants (a fresh handshake), up to
  // kSecureStartAttempts times; nothing has run then, so nothing is lost.
  for (int attempt = 1;; ++attempt) {
    bool stalled = false;
    const int status = supervise(deployment, registry, o, &stalled);
    if (!stalled || attempt == kSecureStartAttempts) return status;
    std::cerr << "singularis deploy: " << deployment.name << ": the secure start stalled (attempt " << attempt << " of "
              << kSecureStartAttempts << "): starting again with new participants\n";
    o.overwrite = true;  // the --record and --metrics files are this run's own now
  }
}

}  // namespace singularis::cli
