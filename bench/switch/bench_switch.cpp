// The controller-switch soak as a benchmark: runs a shipped controller swap with `singularis deploy`
// (default: deploy/controller-swap.xml, realtime at 1 kHz, the plant in one process and the three
// switchable controllers in another), asks for N switches (default 1,000) at random moments over
// DDS, then prints what the plant and the metrics component measured:
//   switches done and seen by the plant, cycles without a command and with two (the plant's
//   counts; in realtime a cycle whose samples were lost to load counts as without, so the plant's
//   commands_missing is printed beside it), the switch latency in cycles and in wall time from the
//   request's arrival (against one control period), ‖Δτ‖∞ at the switch over the median of the
//   100 cycles around it, the same over the 50 cycles after it, and the run's largest ‖Δτ‖∞.
//
//   bench_switch [--deployment FILE] [--switches N] [--domain D] [--transfer-time S] [--gap-ms A,B]
//
// --transfer-time rewrites the controllers' transfer_time (0: no bumpless take-over, for comparison).
#include "switch_client.hpp"

#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <regex>
#include <sstream>

extern char** environ;

namespace {

using switchtest::readFile;
using switchtest::replaceAll;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string file = std::string(BENCH_DEPLOY_DIR) + "/controller-swap.xml";
  int switches = 1000, domain = 190, gap_lo = 2, gap_hi = 30;
  double transfer = -1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--deployment") file = v;
    else if (a == "--switches") switches = std::atoi(v.c_str());
    else if (a == "--domain") domain = std::atoi(v.c_str());
    else if (a == "--transfer-time") transfer = std::atof(v.c_str());
    else if (a == "--gap-ms") std::sscanf(v.c_str(), "%d,%d", &gap_lo, &gap_hi);
    else {
      std::cerr << "usage: bench_switch [--deployment FILE] [--switches N] [--domain D] [--transfer-time S] "
                   "[--gap-ms A,B]\n";
      return 2;
    }
  }
  const std::string tmp = "/tmp/bench-switch-" + std::to_string(getpid());
  const std::string metrics = tmp + ".json", log = tmp + ".log", xml = tmp + ".xml";
  {
    // A copy with absolute paths (and the transfer time asked for).
    std::string text = readFile(file);
    const std::string dir = file.substr(0, file.rfind('/'));
    for (const char* attr : {"file=\"", "value=\""})
      for (const char* sub : {"profiles/", "scenarios/", "robots/"})
        text = replaceAll(text, std::string(attr) + sub, std::string(attr) + dir + "/" + sub);
    if (transfer >= 0.0)
      text = std::regex_replace(text, std::regex("name=\"transfer_time\" value=\"[^\"]*\""),
                                "name=\"transfer_time\" value=\"" + std::to_string(transfer) + "\"");
    std::ofstream(xml) << text;
  }
  std::vector<std::string> args = {BENCH_SINGULARIS, "deploy", xml, "--domain", std::to_string(domain), "--metrics",
                                   metrics};
  std::vector<char*> av;
  for (std::string& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t child = 0;
  if (posix_spawn(&child, BENCH_SINGULARIS, &fa, nullptr, av.data(), environ) != 0) {
    std::cerr << "cannot start singularis deploy\n";
    return 1;
  }
  switchtest::SwitchClient client(domain, "bench");
  if (!client.matched(1, 30.0)) {
    std::cerr << "the deployment's switch service never matched\n";
    kill(child, SIGTERM);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // every process running
  const std::vector<std::string> controllers = {"paper", "dls", "reduced_null"};
  std::mt19937 rng(11);
  std::string active = "paper";
  std::vector<double> latency_s, latency_cycles;
  int done = 0, refused = 0;
  for (int i = 0; i < switches; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(gap_lo, gap_hi)(rng)));
    std::string next;
    do next = controllers[std::uniform_int_distribution<std::size_t>(0, 2)(rng)];
    while (next == active);
    const auto r = client.ask({next}, {});
    if (!r || !r->done()) {
      ++refused;
      if (r) std::cerr << "refused: " << r->reason().to_string() << "\n";
      if (r && r->reason().to_string().find("ran no cycle") != std::string::npos) break;
      continue;
    }
    ++done;
    active = next;
    latency_s.push_back(r->latency());
    latency_cycles.push_back(static_cast<double>(r->effective_cycle() - r->requested_cycle()));
  }
  int status = 0;
  waitpid(child, &status, 0);
  const std::string err = readFile(log);
  const nlohmann::json m = nlohmann::json::parse(readFile(metrics));
  double max_ratio = 0.0, max_after = 0.0;
  std::vector<double> after;
  int null_ratio = 0, with_late = 0;
  double max_ratio_in_time = 0.0;  // over the switches whose two steps both applied their own cycle's command
  for (const auto& s : m.at("switches")) {
    if (s.at("torque_jump_ratio").is_null()) {
      ++null_ratio;
      continue;
    }
    const bool late = s.value("late_steps_at_switch", 0) > 0;
    with_late += late ? 1 : 0;
    max_ratio = std::max(max_ratio, s.at("torque_jump_ratio").get<double>());
    if (!late) max_ratio_in_time = std::max(max_ratio_in_time, s.at("torque_jump_ratio").get<double>());
    if (!s.at("max_torque_jump_ratio_after").is_null()) after.push_back(s.at("max_torque_jump_ratio_after").get<double>());
  }
  max_after = after.empty() ? 0.0 : *std::max_element(after.begin(), after.end());
  std::smatch missing;
  const bool has_missing = std::regex_search(err, missing, std::regex("commands_missing (\\d+)"));
  std::printf("deployment %s (exit %d)\n", file.c_str(), WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  std::printf("switches: %d done, %d refused, %zu seen by the plant (%d without a ratio: a neighbouring cycle lost)\n",
              done, refused, m.at("switches").size(), null_ratio);
  std::printf("cycles without a command: %s (plant commands_missing %s), with two commands: %s\n",
              m.at("cycles_without_command").dump().c_str(), has_missing ? missing[1].str().c_str() : "?",
              m.at("cycles_with_two_commands").dump().c_str());
  std::printf("latency: cycles max %.0f (median %.0f); request arrival to the new controller's first update: "
              "median %.3f ms, p99 %.3f ms, max %.3f ms (control period 1 ms)\n",
              quantile(latency_cycles, 1.0), quantile(latency_cycles, 0.5), quantile(latency_s, 0.5) * 1e3,
              quantile(latency_s, 0.99) * 1e3, quantile(latency_s, 1.0) * 1e3);
  std::printf("torque jump ratio at the switch: max %.4f (%.4f over the %zu switches without a late command at the "
              "switch step or the one before; %d with one); over the 50 cycles after: median %.2f, max %.2f; "
              "run's largest |dtau|inf %.4f N m\n",
              max_ratio, max_ratio_in_time, m.at("switches").size() - static_cast<std::size_t>(null_ratio + with_late),
              with_late, quantile(after, 0.5), max_after, m.at("max_torque_jump").get<double>());
  std::remove(metrics.c_str());
  std::remove(log.c_str());
  std::remove(xml.c_str());
  return 0;
}
