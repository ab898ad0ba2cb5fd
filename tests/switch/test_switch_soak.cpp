// The soak test of controller switching (lockstep, in ctest): the shipped lockstep controller swap
// (deploy/controller-swap-lockstep.xml: three osc_controller instances with the paper, dls and
// reduced-null laws in one switch group) runs a 240 s shuttle through the wrist singularity while a
// DDS client asks for 1,000 switches at random moments (so at random cycles) between the three
// controllers, over the switch service's request and reply topics. The figures are measured by
// the plant (every command that reached it, per cycle, and its source) and the metrics component,
// not by the switching code: zero cycles without a command, zero with two, every switch seen by the
// plant at the cycle the reply gives, the switch latency in cycles (request received to the new
// controller's first command), ‖Δτ‖∞ at each switch against the median of the 100 cycles
// around it (at most 2), and the largest distance of the controlled point from its path over the
// run (at most 6 mm: 10 isolated runs gave 1.4-2.2 mm with the disturbance observer in the
// joint-state path, one per arm; with one observer per controller, which restarted at each switch,
// 55-108 mm, and 2 runs in 3 of the full suite ran 0.2 m off until the safety monitor stopped them;
// with the old friction compensation 4.1-5.1 mm).
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/runtime.hpp"
#include "switch_client.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace {

using switchtest::readFile;
using switchtest::replaceAll;

using namespace singularis::framework;

TEST(SwitchSoak, ThousandRandomSwitchesInLockstep) {
  const std::string deploy_file = std::string(SOAK_DEPLOY_DIR) + "/controller-swap-lockstep.xml";
  std::string text = readFile(deploy_file);
  ASSERT_NE(text.find("scenarios/wrist-shuttle.xml"), std::string::npos);
  text = replaceAll(text, "\"scenarios/wrist-shuttle.xml\"", std::string("\"") + SOAK_DIR + "/shuttle-240s.xml\"");
  const std::string metrics_file = "/tmp/singularis-soak-" + std::to_string(getpid()) + ".json";
  // The metrics component writes its JSON at the end (as `singularis deploy --metrics` sets it).
  text = replaceAll(text, "<trigger inputs=\"truth cmd ref regions audit\"/>",
                    "<trigger inputs=\"truth cmd ref regions audit\"/>\n      <param name=\"file\" value=\"" +
                        metrics_file + "\"/>");
  ASSERT_NE(text.find(metrics_file), std::string::npos);
  ComponentRegistry reg;
  ValidateOptions vo;
  vo.plugin_path = {SOAK_PLUGIN_DIR};
  ValidationResult v = validateDeploymentText(text, deploy_file, reg, vo);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();

  switchtest::SwitchClient client(180);
  RuntimeOptions ro;
  ro.domain = 180;
  Runtime rt(v.deployment, "main", reg, ro);
  rt.start();
  ASSERT_TRUE(client.matched(1));

  const std::vector<std::string> controllers = {"paper", "dls", "reduced_null"};
  std::mt19937 rng(2024);
  std::string active = "paper";
  struct Made {
    std::string from, to;
    std::uint64_t requested, effective;
    double latency;
  };
  std::vector<Made> made;
  int refused = 0;
  while (made.size() < 1000) {
    // A random moment: 0 to 2 ms of wall time, about 0 to 60 lockstep cycles.
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 2000)(rng)));
    std::string next;
    do next = controllers[std::uniform_int_distribution<std::size_t>(0, 2)(rng)];
    while (next == active);
    const bool name_outgoing = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
    const auto reply = client.ask({next}, name_outgoing ? std::vector<std::string>{active} : std::vector<std::string>{});
    ASSERT_TRUE(reply.has_value()) << "no reply to switch " << made.size() + 1;
    if (!reply->done()) {
      // The only acceptable refusal: the run is over (the plant finished, no cycle runs any more).
      ASSERT_NE(reply->reason().to_string().find("ran no cycle"), std::string::npos) << reply->reason().to_string();
      ++refused;
      break;
    }
    made.push_back({active, next, reply->requested_cycle(), reply->effective_cycle(), reply->latency()});
    active = next;
  }
  ASSERT_EQ(made.size(), 1000u) << "the 240 s run ended after " << made.size() << " switches";
  ASSERT_EQ(rt.wait(120.0), Runtime::WaitResult::kFinished) << rt.waitReason();
  rt.settle(0.1, 2.0);
  rt.stop();

  // The plant's own counts.
  for (const ComponentReport& r : rt.report())
    if (r.name == "plant")
      for (const auto& [k, val] : r.counters) {
        if (k == "cycles_without_command" || k == "cycles_with_two_commands") {
          EXPECT_EQ(val, 0.0) << k;
        }
        if (k == "source_changes") {
          EXPECT_EQ(val, 1000.0);
        }
      }
  // The metrics component's figures (from the plant's audit, per cycle).
  const nlohmann::json m = nlohmann::json::parse(readFile(metrics_file));
  if (const char* keep = std::getenv("SOAK_JSON")) {  // keep the metrics JSON (for the figures in docs/)
    std::ofstream(keep) << m.dump(2) << "\n";
  }
  std::remove(metrics_file.c_str());
  EXPECT_EQ(m.at("cycles_without_command"), 0);
  EXPECT_EQ(m.at("cycles_with_two_commands"), 0);
  const auto& switches = m.at("switches");
  ASSERT_EQ(switches.size(), 1000u);
  std::uint64_t max_latency_cycles = 0;
  double max_ratio = 0.0, max_latency_s = 0.0, max_after = 0.0;
  for (std::size_t i = 0; i < 1000; ++i) {
    const auto& s = switches[i];
    // The plant saw each switch where the reply says, from and to the controllers asked.
    EXPECT_EQ(s.at("from"), made[i].from) << i;
    EXPECT_EQ(s.at("to"), made[i].to) << i;
    EXPECT_EQ(s.at("effective_cycle").get<std::uint64_t>(), made[i].effective) << i;
    ASSERT_FALSE(s.at("requested_cycle").is_null()) << i;
    EXPECT_EQ(s.at("requested_cycle").get<std::uint64_t>(), made[i].requested) << i;
    max_latency_cycles = std::max(max_latency_cycles, made[i].effective - made[i].requested);
    max_latency_s = std::max(max_latency_s, made[i].latency);
    ASSERT_FALSE(s.at("torque_jump_ratio").is_null()) << i;
    const double ratio = s.at("torque_jump_ratio").get<double>();
    EXPECT_LE(ratio, 2.0) << "switch " << i << " at cycle " << made[i].effective;
    max_ratio = std::max(max_ratio, ratio);
    if (!s.at("max_torque_jump_ratio_after").is_null())
      max_after = std::max(max_after, s.at("max_torque_jump_ratio_after").get<double>());
  }
  EXPECT_LE(max_latency_cycles, 2u);
  const double max_error_mm = m.at("max_position_error_mm").get<double>();
  EXPECT_LE(max_error_mm, 6.0) << "the switches walked the arm off its path";
  std::printf("SOAK lockstep: switches 1000 (seen by the plant: %zu), cycles without command %d, with two %d, "
              "max latency %llu cycles (%.3f ms wall), max torque jump ratio %.4f (over the 50 cycles after a switch: %.3f), "
              "max path error %.3f mm, %llu cycles\n",
              switches.size(), m.at("cycles_without_command").get<int>(), m.at("cycles_with_two_commands").get<int>(),
              static_cast<unsigned long long>(max_latency_cycles), max_latency_s * 1e3, max_ratio, max_after,
              max_error_mm, static_cast<unsigned long long>(made.back().effective));
}

}  // namespace
