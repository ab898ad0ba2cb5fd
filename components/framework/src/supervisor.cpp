#include "singularis/framework/supervisor.hpp"

#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/shm_cleanup.hpp"

#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace singularis::framework {
namespace {

using Clock = std::chrono::steady_clock;

std::string seconds(double s) {
  std::ostringstream o;
  o << s;
  return o.str();
}

nlohmann::json toJson(const ComponentReport& r) {
  nlohmann::json c;
  c["name"] = r.name;
  c["type"] = r.type;
  c["process"] = r.process;
  c["state"] = toString(r.state);
  c["cycles"] = r.cycles;
  c["exec"] = {r.exec_median, r.exec_p99, r.exec_max};
  c["jitter"] = {r.jitter_median, r.jitter_p99, r.jitter_max};
  c["deadline_misses"] = r.deadline_misses;
  c["missed_cycles"] = r.missed_cycles;
  c["update_errors"] = r.update_errors;
  c["writes"] = r.writes;
  c["write_failures"] = r.write_failures;
  c["samples_received"] = r.samples_received;
  c["samples_overwritten"] = r.samples_overwritten;
  c["foreign_samples"] = r.foreign_samples;
  c["last_cycle"] = r.last_cycle;
  c["activations"] = r.activations;
  c["group"] = r.group;
  c["state_since_cycle"] = r.state_since_cycle;
  c["active_since_cycle"] = r.active_since_cycle;
  c["error"] = r.error;
  c["counters"] = nlohmann::json::array();
  for (const auto& [k, v] : r.counters) c["counters"].push_back({k, v});
  return c;
}

ComponentReport fromJson(const nlohmann::json& c) {
  ComponentReport r;
  r.name = c.at("name");
  r.type = c.at("type");
  r.process = c.at("process");
  const std::string state = c.at("state");
  bool known = false;
  for (LifecycleState s : {LifecycleState::kUnconfigured, LifecycleState::kInactive, LifecycleState::kActive,
                           LifecycleState::kFinished, LifecycleState::kError})
    if (state == toString(s)) {
      r.state = s;
      known = true;
    }
  if (!known) throw std::runtime_error("component '" + r.name + "': unknown state '" + state + "'");
  r.cycles = c.at("cycles");
  r.exec_median = c.at("exec").at(0);
  r.exec_p99 = c.at("exec").at(1);
  r.exec_max = c.at("exec").at(2);
  r.jitter_median = c.at("jitter").at(0);
  r.jitter_p99 = c.at("jitter").at(1);
  r.jitter_max = c.at("jitter").at(2);
  r.deadline_misses = c.at("deadline_misses");
  r.missed_cycles = c.at("missed_cycles");
  r.update_errors = c.at("update_errors");
  r.writes = c.at("writes");
  r.write_failures = c.at("write_failures");
  r.samples_received = c.at("samples_received");
  r.samples_overwritten = c.at("samples_overwritten");
  r.foreign_samples = c.at("foreign_samples");
  r.last_cycle = c.at("last_cycle");
  r.activations = c.at("activations");
  r.group = c.at("group");
  r.state_since_cycle = c.at("state_since_cycle");
  r.active_since_cycle = c.at("active_since_cycle");
  r.error = c.at("error");
  for (const auto& kv : c.at("counters")) r.counters.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<double>());
  return r;
}

// Who a follower's reason blames. Reasons nest as processes hear of each other's failures:
// "process 'control' failed: process 'plant' was not heard from for 50 ms (...)" is control's
// finding about plant, relayed by a third process. The innermost clause names the culprit; the
// process whose finding it was is the one that wrapped it last (or the reporter itself).
struct Blame {
  std::string culprit;  // the process the innermost clause names
  std::string finder;   // the process that wrapped that clause ("": the reporter, or the culprit itself)
  std::string tail;     // what follows "process 'culprit' failed" in the headline
};

Blame blame(const std::string& reason) {
  Blame b;
  std::string inner = reason;  // starts "process '"
  for (int depth = 0; depth < 8; ++depth) {
    const std::size_t end = inner.find('\'', 9);
    if (inner.rfind("process '", 0) != 0 || end == std::string::npos) break;
    const std::string name = inner.substr(9, end - 9);
    const std::string rest = inner.substr(end + 1);
    if (b.culprit.empty() || name != b.culprit) b.finder = b.culprit;
    b.culprit = name;
    const std::size_t starting = rest.find(" was starting: ");
    if (rest.rfind(" failed: process '", 0) == 0) {
      inner = rest.substr(9);
      continue;
    }
    if (rest.rfind(" failed while process '", 0) == 0 && starting != std::string::npos &&
        rest.compare(starting + 15, 9, "process '") == 0) {
      inner = rest.substr(starting + 15);
      continue;
    }
    if (rest.rfind(" failed: ", 0) == 0)
      b.tail = ": " + rest.substr(9);
    else if (rest.rfind(" failed", 0) == 0)
      b.tail = rest.substr(7);  // " while process 'y' was starting: ..."
    else if (rest.rfind(" was ", 0) == 0 || rest.rfind(" is ", 0) == 0)
      b.tail = ": it" + rest;  // " was not heard from for 60 ms ..."
    else
      b.tail = ": " + inner;  // "process 'plant' component 'plant' is in error: ..."
    break;
  }
  if (b.tail.empty()) b.tail = ": " + inner;
  if (b.finder == b.culprit) b.finder.clear();
  return b;
}

}  // namespace

void writeProcessReport(const std::string& path, const std::vector<ComponentReport>& report,
                        const std::string& reason, const std::vector<RefusedRequest>& refused) {
  nlohmann::json j;
  j["reason"] = reason;
  j["components"] = nlohmann::json::array();
  for (const ComponentReport& r : report) j["components"].push_back(toJson(r));
  j["refused_requests"] = nlohmann::json::array();
  for (const RefusedRequest& r : refused)
    j["refused_requests"].push_back({{"who", r.who}, {"what", r.what}, {"why", r.why}, {"count", r.count}});
  writeFileAtomically(path, j.dump() + "\n");
}

ProcessReport readProcessReport(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    const nlohmann::json j = nlohmann::json::parse(text.str());
    ProcessReport r;
    r.reason = j.at("reason").get<std::string>();
    for (const auto& c : j.at("components")) r.components.push_back(fromJson(c));
    if (j.contains("refused_requests"))
      for (const auto& x : j.at("refused_requests"))
        r.refused.push_back({x.at("who"), x.at("what"), x.at("why"), x.at("count")});
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

const ProcessOutcome* SupervisorResult::find(const std::string& process) const {
  for (const ProcessOutcome& p : processes)
    if (p.name == process) return &p;
  return nullptr;
}

std::string SupervisorResult::formatReasons() const {
  std::string s;
  for (const ProcessOutcome& p : processes) s += "  " + p.name + ": " + p.reason + "\n";
  return s;
}

Supervisor::Supervisor(SupervisorOptions options) : options_(std::move(options)), dir_("singularis-deploy") {}

Supervisor::~Supervisor() {
  // What still runs is killed; its shared-memory files go too. Then ~TemporaryDirectory.
  for (Child& c : children_) {
    if (!c.process.running()) continue;
    c.process.signal(SIGKILL);
    if (!c.process.waitFor(5.0)) continue;
    try {
      ended(c);
    } catch (...) {  // a destructor does not throw; the files stay
    }
  }
}

std::string Supervisor::reportFile(const std::string& name) const { return dir_.path() + "/" + name + ".report.json"; }

void Supervisor::start(const std::string& name, const std::string& executable, std::vector<std::string> args) {
  for (const Child& c : children_)
    if (c.name == name) throw std::runtime_error("a process named '" + name + "' is already supervised");
  std::remove(reportFile(name).c_str());
  const auto started = std::chrono::system_clock::now();
  Child c{name, ChildProcess::start(executable, std::move(args), options_.program + ": cannot start process '" + name + "'"),
          false, started, {}};
  children_.push_back(std::move(c));
}

pid_t Supervisor::pid(const std::string& name) const {
  for (const Child& c : children_)
    if (c.name == name) return c.process.pid();
  return -1;
}

bool Supervisor::anyRunning() const {
  for (const Child& c : children_)
    if (c.process.running()) return true;
  return false;
}

void Supervisor::stopAll(Clock::time_point now) {
  if (stopping_) return;
  stopping_ = true;
  stop_sent_ = now;
  // SIGCONT after SIGTERM (as systemd does): a stopped child (SIGSTOP, a debugger) receives the
  // SIGTERM and stops cleanly, instead of waiting for the stop timeout's SIGKILL.
  for (const Child& c : children_) {
    c.process.signal(SIGTERM);
    c.process.signal(SIGCONT);
  }
}

// The reason a child's report gives, if it wrote one ("" otherwise).
std::string Supervisor::reportedReason(const std::string& name) const {
  std::ifstream probe(reportFile(name));
  if (!probe) return "";
  try {
    return readProcessReport(reportFile(name)).reason;
  } catch (const std::exception&) {
    return "";
  }
}

void Supervisor::requestStop() {
  stop_requested_ = true;
  stopAll(Clock::now());
}

void Supervisor::fail(const std::string& name, const std::string& why) {
  failures_.push_back("process '" + name + "' failed (" + why + ")");
  stopAll(Clock::now());
}

void Supervisor::ended(Child& c) {
  if (options_.shm_dir.empty()) return;
  c.shm_removed = removeShmOfDeadProcess(c.process.pid(), c.started, options_.shm_dir);
}

Supervisor::WaitResult Supervisor::wait(double timeout_s) {
  const Clock::time_point start = Clock::now();
  while (true) {
    // The children that ended since the last look; those whose own reason is about themselves
    // (or who left none) first, so that a follower that ended in the same pass as the process it
    // follows is seen after it.
    std::vector<std::pair<Child*, std::string>> failed;
    for (Child& c : children_) {
      if (!c.process.running() || c.process.poll()) continue;
      ended(c);
      const Clock::time_point now = Clock::now();
      if (!any_ended_) first_end_ = now;
      any_ended_ = true;
      if (c.process.succeeded() || c.killed) continue;
      const std::string why = reportedReason(c.name);
      // A process still starting when this supervisor stopped the run (SIGTERM) gives up its start:
      // it followed the stop, it did not fail (a slow start on a loaded machine, seen in CI).
      if (stopping_ && why == "process '" + c.name + "': start cancelled") continue;
      failed.emplace_back(&c, why);
    }
    const auto aboutAnother = [](const Child& c, const std::string& why) {
      return why.rfind("process '", 0) == 0 && why.rfind("process '" + c.name + "'", 0) != 0;
    };
    std::stable_sort(failed.begin(), failed.end(), [&](const auto& a, const auto& b) {
      return !aboutAnother(*a.first, a.second) && aboutAnother(*b.first, b.second);
    });
    for (const auto& [c, why] : failed) {
      const std::string own = "process '" + c->name + "' failed (" + describeExit(c->process.waitStatus()) + ")" +
                              (why.empty() ? std::string() : ": " + why);
      if (aboutAnother(*c, why)) {
        // A process that stopped because another one failed (its supervision found it, and its
        // report says so) is not a failure of its own: the news is the process its reason names,
        // and the headline names that one. Once that one's failure is known, it is not news.
        if (failures_.empty()) {
          const Blame b = blame(why);
          failures_.push_back("process '" + b.culprit + "' failed" + b.tail + " (" +
                              (b.finder.empty() || b.finder == c->name ? "" : "found by process '" + b.finder + "', ") +
                              "reported by process '" + c->name + "', which then stopped: " +
                              describeExit(c->process.waitStatus()) + ")");
          culprits_.push_back(b.culprit);
        }
      } else if (!failures_.empty() && culprits_.size() == 1 && culprits_.front() == c->name &&
                 failures_.size() == 1) {
        // The culprit's own account, after a follower's: it replaces the follower's words.
        failures_.front() = own;
        culprits_.front().clear();
      } else {
        failures_.push_back(own);
      }
      stopAll(Clock::now());
    }
    if (!anyRunning()) return WaitResult::kEnded;
    const Clock::time_point now = Clock::now();
    if (!stopping_ && options_.cancelled && options_.cancelled()) requestStop();
    // A process that ended cleanly tells the others over DDS; give them time to follow.
    if (any_ended_ && !stopping_ && now - first_end_ > std::chrono::duration<double>(options_.follow_timeout))
      stopAll(now);
    if (stopping_ && !killed_ && now - stop_sent_ > std::chrono::duration<double>(options_.stop_timeout)) {
      for (Child& c : children_)
        if (c.process.running()) {
          c.killed = true;
          failures_.push_back("process '" + c.name + "' did not stop within " + seconds(options_.stop_timeout) +
                              " s of SIGTERM: killed");
          c.process.signal(SIGKILL);
        }
      killed_ = true;
    }
    if (timeout_s >= 0.0 && now - start >= std::chrono::duration<double>(timeout_s)) return WaitResult::kTimeout;
    std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_period));
  }
}

SupervisorResult Supervisor::result() {
  if (anyRunning()) throw std::logic_error("Supervisor::result() while processes are running: wait() first");
  SupervisorResult r;
  r.failures = failures_;
  r.stop_requested = stop_requested_;
  for (const Child& c : children_) {
    ProcessOutcome o;
    o.name = c.name;
    o.wait_status = c.process.waitStatus();
    o.shm_removed = c.shm_removed;
    const std::string file = reportFile(c.name);
    std::ifstream probe(file);
    if (!probe) {
      o.reason = "no report (" + describeExit(o.wait_status) + ")";
    } else {
      try {
        ProcessReport p = readProcessReport(file);
        o.has_report = true;
        o.reason = p.reason;
        o.refused = std::move(p.refused);
        for (ComponentReport& cr : p.components) r.components.push_back(std::move(cr));
      } catch (const std::exception& e) {
        o.reason = std::string("unreadable report (") + e.what() + ")";
      }
    }
    std::remove(file.c_str());
    r.processes.push_back(std::move(o));
  }
  for (const ComponentReport& c : r.components)
    if (c.state == LifecycleState::kError)
      r.failures.push_back("process '" + c.process + "' component '" + c.name + "' (" + c.type + ") failed: " + c.error);
  return r;
}

}  // namespace singularis::framework
