// singularis deploy: runs a deployment.
//
// Without --process, the supervisor: validates the file, starts every process the file declares as
// an operating-system process of its own (this program again, with --process NAME), forwards
// SIGINT/SIGTERM to them, stops the others when one fails or dies, and at the end prints one
// monitoring table for every component of every process and, when the deployment has a `metrics`
// component, its metrics table. With --process NAME, one process of the deployment in this
// process (how a deployment spans machines: the same file on each host, DDS discovery joins them).
//
// Exit status: 0 when every process ended cleanly; 1 when a component or a process failed (the
// message names it); 2 for a bad command line or a deployment that does not validate (nothing
// was started).
#include "args.hpp"
#include "commands.hpp"
#include "report.hpp"

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/runtime.hpp"

#include <nlohmann/json.hpp>

#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace singularis::cli {
namespace {
namespace fw = singularis::framework;

volatile std::sig_atomic_t g_signal = 0;
void onSignal(int s) { g_signal = s; }

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct Options {
  std::string file;
  std::optional<std::string> process;
  std::optional<int> domain;
  std::optional<double> duration;
  std::optional<std::string> metrics;
  std::optional<std::string> report_out;  // (internal) the child's report, for the supervisor
  std::optional<std::string> record;      // record every topic to this MCAP file from the first cycle
  int extra_readers = 0;                  // (internal) readers outside the deployment (the recorder)
  bool quiet = false;
};

std::vector<const fw::ComponentSpec*> metricsComponents(const fw::Deployment& d, const std::string& process = "") {
  std::vector<const fw::ComponentSpec*> v;
  for (const fw::ProcessSpec& p : d.processes)
    for (const fw::ComponentSpec& c : p.components)
      if (c.type == "metrics" && (process.empty() || p.name == process)) v.push_back(&c);
  return v;
}

nlohmann::json reportToJson(const std::vector<fw::ComponentReport>& report, const std::string& reason) {
  nlohmann::json j;
  j["reason"] = reason;
  j["components"] = nlohmann::json::array();
  for (const fw::ComponentReport& r : report) {
    nlohmann::json c;
    c["name"] = r.name;
    c["type"] = r.type;
    c["process"] = r.process;
    c["state"] = fw::toString(r.state);
    c["cycles"] = r.cycles;
    c["exec"] = {r.exec_median, r.exec_p99, r.exec_max};
    c["jitter"] = {r.jitter_median, r.jitter_p99, r.jitter_max};
    c["deadline_misses"] = r.deadline_misses;
    c["missed_cycles"] = r.missed_cycles;
    c["update_errors"] = r.update_errors;
    c["writes"] = r.writes;
    c["write_failures"] = r.write_failures;
    c["samples_received"] = r.samples_received;
    c["last_cycle"] = r.last_cycle;
    c["group"] = r.group;
    c["active_since_cycle"] = r.active_since_cycle;
    c["activations"] = r.activations;
    c["error"] = r.error;
    c["counters"] = nlohmann::json::array();
    for (const auto& [k, v] : r.counters) c["counters"].push_back({k, v});
    j["components"].push_back(c);
  }
  return j;
}

fw::ComponentReport reportFromJson(const nlohmann::json& c) {
  fw::ComponentReport r;
  r.name = c.at("name");
  r.type = c.at("type");
  r.process = c.at("process");
  const std::string state = c.at("state");
  for (fw::LifecycleState s : {fw::LifecycleState::kUnconfigured, fw::LifecycleState::kInactive,
                               fw::LifecycleState::kActive, fw::LifecycleState::kFinished, fw::LifecycleState::kError})
    if (state == fw::toString(s)) r.state = s;
  r.cycles = c.at("cycles");
  r.exec_median = c.at("exec")[0];
  r.exec_p99 = c.at("exec")[1];
  r.exec_max = c.at("exec")[2];
  r.jitter_median = c.at("jitter")[0];
  r.jitter_p99 = c.at("jitter")[1];
  r.jitter_max = c.at("jitter")[2];
  r.deadline_misses = c.at("deadline_misses");
  r.missed_cycles = c.at("missed_cycles");
  r.update_errors = c.at("update_errors");
  r.writes = c.at("writes");
  r.write_failures = c.at("write_failures");
  r.samples_received = c.at("samples_received");
  r.last_cycle = c.at("last_cycle");
  r.group = c.value("group", std::string());
  r.active_since_cycle = c.value("active_since_cycle", std::uint64_t{0});
  r.activations = c.value("activations", std::uint64_t{0});
  r.error = c.at("error");
  for (const auto& kv : c.at("counters")) r.counters.emplace_back(kv[0].get<std::string>(), kv[1].get<double>());
  return r;
}

void writeText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error("cannot write '" + path + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot write '" + path + "'");
}

std::optional<std::string> readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---- one process ----

int runOneProcess(fw::Deployment deployment, fw::ComponentRegistry& registry, const Options& o) {
  const std::string& name = *o.process;
  const fw::ProcessSpec* spec = deployment.findProcess(name);
  if (spec == nullptr) {
    std::string names;
    for (const fw::ProcessSpec& p : deployment.processes) names += (names.empty() ? "" : ", ") + p.name;
    throw UsageError("--process: no process '" + name + "' in " + o.file + " (its processes: " + names + ")");
  }
  if (o.metrics) {
    // The metrics component of this process writes the file when the run ends.
    for (fw::ProcessSpec& p : deployment.processes) {
      if (p.name != name) continue;
      for (fw::ComponentSpec& c : p.components) {
        if (c.type != "metrics") continue;
        bool set = false;
        for (fw::ParamSetting& s : c.params)
          if (s.name == "file") {
            s.value = *o.metrics;
            set = true;
          }
        if (!set) c.params.push_back(fw::ParamSetting{"file", *o.metrics, c.where, c.where});
      }
    }
  }
  fw::RuntimeOptions ro;
  ro.domain = o.domain;
  ro.duration = o.duration;
  ro.extra_readers = o.extra_readers;
  ro.cancelled = [] { return g_signal != 0; };
  installSignalHandlers();
  fw::Runtime runtime(deployment, name, registry, ro);
  std::string reason;
  int status = 0;
  try {
    runtime.start();
  } catch (const fw::RuntimeError& e) {
    std::cerr << "singularis deploy: process '" << name << "' did not start: " << e.what() << "\n";
    if (o.report_out) writeText(*o.report_out, reportToJson(runtime.report(), e.what()).dump() + "\n");
    return 1;
  }
  while (true) {
    if (g_signal != 0) {
      reason = std::string("stopped by ") + (g_signal == SIGINT ? "SIGINT" : "SIGTERM");
      break;
    }
    const fw::Runtime::WaitResult r = runtime.wait(0.05);
    if (r == fw::Runtime::WaitResult::kTimeout) continue;
    reason = runtime.waitReason();
    if (r == fw::Runtime::WaitResult::kError || r == fw::Runtime::WaitResult::kPeerFailed) status = 1;
    // Lockstep: let the cycles in flight complete (a metrics component's last one) before stopping.
    // Realtime has no such tail (the periodic components never go quiet): stop at once.
    if ((r == fw::Runtime::WaitResult::kFinished || r == fw::Runtime::WaitResult::kPeerStopped) &&
        deployment.time_mode == fw::TimeMode::kLockstep && g_signal == 0)
      runtime.settle(0.1, 2.0);
    break;
  }
  runtime.stop();
  const std::vector<fw::ComponentReport> report = runtime.report();
  for (const fw::ComponentReport& r : report)
    if (r.state == fw::LifecycleState::kError) {
      status = 1;
      std::cerr << "singularis deploy: process '" << name << "' component '" << r.name << "' (" << r.type
                << ") failed: " << r.error << "\n";
    }
  if (o.report_out) {
    writeText(*o.report_out, reportToJson(report, reason).dump() + "\n");
  } else if (!o.quiet) {
    std::ostringstream text;
    text << "process '" << name << "': " << reason << "\n" << fw::formatReport(report);
    std::cerr << text.str();
  }
  if (!o.report_out && o.metrics && !metricsComponents(deployment, name).empty()) {
    if (const auto json = readText(*o.metrics)) std::cout << metricsMarkdownTable({nlohmann::ordered_json::parse(*json)});
  }
  return status;
}

// ---- the supervisor ----

struct Child {
  std::string process;
  pid_t pid = -1;
  std::string report_file;
  bool running = false;
  int wait_status = 0;
};

std::string describeExit(int st) {
  if (WIFEXITED(st)) return "exit status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("killed by signal ") + std::to_string(WTERMSIG(st)) + " (" +
                              strsignal(WTERMSIG(st)) + ")";
  return "status " + std::to_string(st);
}

int supervise(const fw::Deployment& deployment, const Options& o) {
  char tmpl[] = "/tmp/singularis-deploy-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  if (dir == nullptr) throw std::runtime_error(std::string("cannot create a temporary directory: ") + strerror(errno));
  const std::string tmp = dir;
  const auto metrics_specs = metricsComponents(deployment);
  std::string metrics_file;
  if (!metrics_specs.empty()) metrics_file = o.metrics ? *o.metrics : tmp + "/metrics.json";
  if (o.metrics) std::remove(o.metrics->c_str());  // a failed run must not leave an old file behind

  installSignalHandlers();
  std::vector<Child> children;
  const int domain = o.domain ? *o.domain : deployment.domain;
  const pid_t parent = getpid();
  auto spawn = [&](std::vector<std::string> args, const std::string& what) {
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + strerror(errno));
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the supervisor
      if (getppid() != parent) _exit(1);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv("/proc/self/exe", argv.data());
      std::fprintf(stderr, "singularis deploy: cannot start %s: %s\n", what.c_str(), strerror(errno));
      _exit(127);
    }
    return pid;
  };

  // The recorder first: every writer of the deployment then waits for its reader (extra_readers),
  // so that cycle 0 is in the file.
  pid_t recorder = -1;
  if (o.record) {
    const std::string ready = tmp + "/record.ready";
    recorder = spawn({"singularis", "record", "--output", *o.record, "--domain", std::to_string(domain), "--deployment",
                      o.file, "--ready-file", ready, "--quiet"},
                     "the recorder");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!readText(ready)) {
      int st = 0;
      if (waitpid(recorder, &st, WNOHANG) == recorder)
        throw std::runtime_error("the recorder failed to start (" + describeExit(st) + ")");
      if (std::chrono::steady_clock::now() > deadline) {
        kill(recorder, SIGKILL);
        throw std::runtime_error("the recorder did not start within 20 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  for (const fw::ProcessSpec& p : deployment.processes) {
    Child c;
    c.process = p.name;
    c.report_file = tmp + "/" + p.name + ".report.json";
    std::vector<std::string> args = {"singularis", "deploy", o.file, "--process", p.name, "--domain",
                                     std::to_string(domain), "--report-out", c.report_file};
    if (o.duration) {
      std::ostringstream s;
      s.precision(17);
      s << *o.duration;
      args.insert(args.end(), {"--duration", s.str()});
    }
    for (const fw::ComponentSpec& m : p.components)
      if (m.type == "metrics") {
        args.insert(args.end(), {"--metrics", metrics_file});
        break;
      }
    if (o.record) args.insert(args.end(), {"--extra-readers", "1"});
    const pid_t pid = spawn(args, "process '" + p.name + "'");
    c.pid = pid;
    c.running = true;
    children.push_back(c);
  }
  if (!o.quiet)
    std::cerr << "singularis deploy: " << deployment.name << ": " << children.size() << " process"
              << (children.size() == 1 ? "" : "es") << " on domain " << domain << "\n";

  std::vector<std::string> failures;
  bool stopping = false;
  std::chrono::steady_clock::time_point stop_sent{}, first_exit{};
  bool any_exited = false;
  auto signalAll = [&](int sig) {
    for (Child& c : children)
      if (c.running) kill(c.pid, sig);
  };
  while (true) {
    bool any_running = false;
    for (Child& c : children) {
      if (!c.running) continue;
      int st = 0;
      const pid_t r = waitpid(c.pid, &st, WNOHANG);
      if (r == c.pid) {
        c.running = false;
        c.wait_status = st;
        if (!any_exited) first_exit = std::chrono::steady_clock::now();
        any_exited = true;
        if (!(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
          failures.push_back("process '" + c.process + "' failed (" + describeExit(st) + ")");
          if (!stopping) {
            stopping = true;
            stop_sent = std::chrono::steady_clock::now();
            signalAll(SIGTERM);
          }
        }
      } else {
        any_running = true;
      }
    }
    if (!any_running) break;
    const auto now = std::chrono::steady_clock::now();
    if (g_signal != 0 && !stopping) {
      stopping = true;
      stop_sent = now;
      signalAll(SIGTERM);
    }
    // A process that ended cleanly tells the others over DDS; give them time to follow.
    if (any_exited && !stopping && now - first_exit > std::chrono::seconds(15)) {
      stopping = true;
      stop_sent = now;
      signalAll(SIGTERM);
    }
    if (stopping && now - stop_sent > std::chrono::seconds(10)) {
      for (Child& c : children)
        if (c.running) failures.push_back("process '" + c.process + "' did not stop within 10 s of SIGTERM: killed");
      signalAll(SIGKILL);
      stop_sent = now + std::chrono::hours(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  if (recorder > 0) {
    // Every sample of the run has been sent; the recorder takes what it still holds and completes the file.
    kill(recorder, SIGINT);
    int st = 0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (waitpid(recorder, &st, WNOHANG) != recorder) {
      if (std::chrono::steady_clock::now() > deadline) {
        kill(recorder, SIGKILL);
        waitpid(recorder, &st, 0);
        failures.push_back("the recorder did not stop within 30 s: killed (run singularis record --recover " +
                           *o.record + ")");
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!(WIFEXITED(st) && WEXITSTATUS(st) == 0) && failures.empty())
      failures.push_back("the recorder failed (" + describeExit(st) + ")");
  }
  std::vector<fw::ComponentReport> all;
  std::ostringstream reasons;
  for (const Child& c : children) {
    const auto text = readText(c.report_file);
    if (!text) {
      reasons << "  " << c.process << ": no report (" << describeExit(c.wait_status) << ")\n";
      continue;
    }
    try {
      const nlohmann::json j = nlohmann::json::parse(*text);
      reasons << "  " << c.process << ": " << j.at("reason").get<std::string>() << "\n";
      for (const auto& r : j.at("components")) all.push_back(reportFromJson(r));
    } catch (const std::exception& e) {
      reasons << "  " << c.process << ": unreadable report (" << e.what() << ")\n";
    }
  }
  if (!o.quiet) std::cerr << "singularis deploy: " << deployment.name << " ended\n" << reasons.str() << fw::formatReport(all);
  for (const fw::ComponentReport& r : all)
    if (r.state == fw::LifecycleState::kError)
      failures.push_back("process '" + r.process + "' component '" + r.name + "' (" + r.type + ") failed: " + r.error);
  int status = failures.empty() ? 0 : 1;
  for (const std::string& f : failures) std::cerr << "singularis deploy: " << f << "\n";
  if (!metrics_file.empty()) {
    if (const auto json = readText(metrics_file)) {
      std::cout << metricsMarkdownTable({nlohmann::ordered_json::parse(*json)});
    } else if (status == 0 && g_signal == 0) {
      std::cerr << "singularis deploy: the metrics component wrote no metrics (no cycle recorded)\n";
      status = 1;
    }
  }
  if (!o.metrics && !metrics_file.empty()) std::remove(metrics_file.c_str());
  for (const Child& c : children) std::remove(c.report_file.c_str());
  rmdir(tmp.c_str());
  return status;
}

}  // namespace

int runDeployCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, {"process", "domain", "duration", "metrics", "report-out", "record", "extra-readers"},
                  {"quiet"});
  if (args.positional().size() != 1)
    throw UsageError("expected one deployment file: singularis deploy FILE.xml [--process NAME] [--domain N] "
                     "[--duration S] [--metrics FILE]");
  Options o;
  o.file = args.positional().front();
  if (args.has("process")) o.process = args.get("process");
  if (args.has("domain")) {
    const double d = parseNumber(args.get("domain"), "domain");
    if (d < 0 || d > 232 || d != static_cast<int>(d)) throw UsageError("--domain: expected an integer in [0, 232]");
    o.domain = static_cast<int>(d);
  }
  if (args.has("duration")) {
    const double s = parseNumber(args.get("duration"), "duration");
    if (!(s > 0.0)) throw UsageError("--duration: expected a positive number of seconds");
    o.duration = s;
  }
  if (args.has("metrics")) o.metrics = args.get("metrics");
  if (args.has("report-out")) o.report_out = args.get("report-out");
  o.quiet = args.has("quiet");
  if (args.has("record")) {
    if (args.has("process"))
      throw UsageError("--record records the whole deployment from the supervisor; with --process, run "
                       "singularis record -o FILE beside the processes");
    o.record = args.get("record");
  }
  if (args.has("extra-readers")) {
    const double n = parseNumber(args.get("extra-readers"), "extra-readers");
    if (n < 0 || n > 16 || n != static_cast<int>(n)) throw UsageError("--extra-readers: expected a count in [0, 16]");
    o.extra_readers = static_cast<int>(n);
  }

  fw::ComponentRegistry registry;
  fw::ValidateOptions vo;
  vo.domain = o.domain;
  const fw::ValidationResult v = fw::validateDeployment(o.file, registry, vo);
  if (!v.ok()) {
    std::cerr << v.diagnostics.format();
    return kUsageExit;
  }
  if (o.metrics && metricsComponents(v.deployment, o.process.value_or("")).empty() && !o.report_out)
    throw UsageError("--metrics: " + o.file + " has no component of type 'metrics'" +
                     (o.process ? " in process '" + *o.process + "'" : std::string()) +
                     " (add one: <component type=\"metrics\" ...>)");
  if (o.process) return runOneProcess(v.deployment, registry, o);
  return supervise(v.deployment, o);
}

}  // namespace singularis::cli
