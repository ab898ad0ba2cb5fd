// formatReport: the end-of-run report as a text table (see runtime.hpp).
#include "singularis/framework/runtime.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

namespace singularis::framework {

std::string formatReport(const std::vector<ComponentReport>& report) {
  std::ostringstream o;
  auto us = [](double s) {
    std::ostringstream t;
    t << std::fixed << std::setprecision(1) << s * 1e6;
    return t.str();
  };
  bool several = false;
  for (const ComponentReport& r : report) several = several || r.process != report.front().process;
  if (several) o << std::left << std::setw(12) << "process";
  o << std::left << std::setw(20) << "component" << std::setw(12) << "state" << std::right << std::setw(10) << "cycles"
    << std::setw(10) << "exec p50" << std::setw(10) << "p99" << std::setw(10) << "max" << std::setw(11) << "jitter p50"
    << std::setw(10) << "p99" << std::setw(10) << "max" << std::setw(8) << "late" << std::setw(8) << "missed"
    << std::setw(8) << "errors" << std::setw(10) << "w-fail" << std::setw(9) << "foreign"
    << "\n";
  for (const ComponentReport& r : report) {
    if (several) o << std::left << std::setw(12) << r.process;
    o << std::left << std::setw(20) << r.name << std::setw(12) << toString(r.state) << std::right << std::setw(10)
      << r.cycles << std::setw(10) << us(r.exec_median) << std::setw(10) << us(r.exec_p99) << std::setw(10)
      << us(r.exec_max) << std::setw(11) << us(r.jitter_median) << std::setw(10) << us(r.jitter_p99) << std::setw(10)
      << us(r.jitter_max) << std::setw(8) << r.deadline_misses << std::setw(8) << r.missed_cycles << std::setw(8)
      << r.update_errors << std::setw(10) << r.write_failures << std::setw(9) << r.foreign_samples << "\n";
    if (!r.error.empty()) o << "  " << r.name << ": " << r.error << "\n";
    if (!r.counters.empty()) {
      o << "  " << r.name << ":";
      for (std::size_t i = 0; i < r.counters.size(); ++i)
        o << (i ? ", " : " ") << r.counters[i].first << " " << r.counters[i].second;
      o << "\n";
    }
  }
  o << "(times in microseconds; late = deadline misses; foreign = samples refused from writers outside the "
       "deployment)\n";
  // Switch groups: the active member, since when, and the switches made (activations beyond the first).
  std::vector<std::string> groups;
  for (const ComponentReport& r : report)
    if (!r.group.empty() && std::find(groups.begin(), groups.end(), r.process + "\n" + r.group) == groups.end())
      groups.push_back(r.process + "\n" + r.group);
  for (const std::string& key : groups) {
    const std::string process = key.substr(0, key.find('\n')), group = key.substr(key.find('\n') + 1);
    std::string active = "none";
    std::uint64_t since = 0, activations = 0, initial = 0;
    for (const ComponentReport& r : report) {
      if (r.process != process || r.group != group) continue;
      activations += r.activations;
      if (r.state == LifecycleState::kActive || r.state == LifecycleState::kFinished) {
        active = "'" + r.name + "'";
        since = r.active_since_cycle;
      }
    }
    initial = activations > 0 ? 1 : 0;
    o << "switch group '" << group << "' (process '" << process << "'): " << active << " active since cycle " << since
      << ", " << (activations - initial) << " switches\n";
  }
  return o.str();
}

std::string formatRefusedRequests(const std::string& process, const std::vector<RefusedRequest>& refused) {
  std::uint64_t total = 0;
  for (const RefusedRequest& r : refused) total += r.count;
  if (total == 0) return "";
  std::ostringstream o;
  o << "process '" << process << "' refused " << total << " switch or load request" << (total == 1 ? "" : "s")
    << " from outside the deployment:";
  for (const RefusedRequest& r : refused)
    o << "\n  " << r.count << " x " << r.who << ": " << r.what << (r.why.empty() ? "" : " (" + r.why + ")");
  return o.str();
}

}  // namespace singularis::framework
