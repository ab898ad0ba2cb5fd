// The runtime end to end, through real DDS entities created from the shipped QoS profiles:
// a lockstep loop in one process, a switch between two controllers at a cycle boundary, a
// periodic realtime pair with status publication, the loop split over two participants, and
// components that throw during start-up.
#include "singularis/framework/runtime.hpp"
#include "singularis/msg/ComponentStatusPubSubTypes.h"
#include "runtime_test_support.hpp"
#include "test_components.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace {

using namespace singularis::framework;
namespace fdds = eprosima::fastdds::dds;

std::string path(const std::string& f) { return std::string(FWTEST_DIR) + "/" + f; }

using fwtest::onDomain;
using fwtest::validated;
using fwtest::waitFor;


// The loop of lockstep_loop.xml computed directly: q0 = [0, 1], ref p_x = 0.5,
// tau_i = kp (p_x - q_i), q_i += dt tau_i.
std::vector<double> expectedTau0(int cycles, double kp, double dt) {
  std::vector<double> tau;
  double q[2] = {0.0, 1.0};
  for (int k = 0; k < cycles; ++k) {
    const double t0 = kp * (0.5 - q[0]);
    const double t1 = kp * (0.5 - q[1]);
    tau.push_back(t0);
    q[0] += dt * t0;
    q[1] += dt * t1;
  }
  return tau;
}


TEST(Runtime, LockstepLoopInOneProcess) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/lockstep_loop.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(91));
  rt.start();
  ASSERT_EQ(rt.wait(30.0), Runtime::WaitResult::kFinished) << formatReport(rt.report());
  auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  auto* ctrl = dynamic_cast<fwtest::Controller*>(rt.find("controller"));
  ASSERT_NE(plant, nullptr);
  ASSERT_NE(ctrl, nullptr);
  const std::vector<double> expected = expectedTau0(500, 20.0, 0.001);
  ASSERT_EQ(plant->cycles_seen.size(), 500u);
  for (std::size_t k = 0; k < 500; ++k) {
    ASSERT_EQ(plant->cycles_seen[k], k);
    ASSERT_EQ(plant->commands_per_cycle[k], 1) << k;
    ASSERT_EQ(plant->sources[k], "controller");
    ASSERT_DOUBLE_EQ(plant->tau0[k], expected[k]) << k;
  }
  EXPECT_EQ(ctrl->mismatched_cycles, 0);
  EXPECT_EQ(rt.state("plant"), LifecycleState::kFinished);
  rt.stop();
  for (const ComponentReport& r : rt.report()) {
    EXPECT_EQ(r.update_errors, 0u) << r.name;
    EXPECT_EQ(r.write_failures, 0u) << r.name;
    EXPECT_EQ(r.missed_cycles, 0u) << r.name;
    EXPECT_GE(r.cycles, 500u) << r.name;
    EXPECT_GT(r.exec_max, 0.0) << r.name;
    // The report gives the state the run ended in; stop() then deactivated and cleaned up.
    EXPECT_EQ(r.state, r.name == "plant" ? LifecycleState::kFinished : LifecycleState::kActive) << r.name;
    EXPECT_EQ(rt.state(r.name), LifecycleState::kUnconfigured) << r.name;
  }
  EXPECT_NE(formatReport(rt.report()).find("controller"), std::string::npos);
}

// A component triggered by two inputs, one of which lost the samples of some cycles (before
// they reached its ring): it skips the cycles that can no longer complete, counts them as missed,
// and runs on to the end, instead of holding them in its rings for ever.
TEST(Runtime, CyclesThatCanNoLongerCompleteAreSkipped) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/lossy_watch.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(97));
  rt.start();
  ASSERT_EQ(rt.wait(30.0), Runtime::WaitResult::kFinished) << formatReport(rt.report());
  // The plant wrote the states of cycles 0..500; the watcher, beside the loop, may still be behind.
  ASSERT_TRUE(waitFor([&] { return fwtest::lastCycle(rt, "watch") >= 500; }, 10.0)) << formatReport(rt.report());
  rt.stop();
  const auto* watch = dynamic_cast<const fwtest::Watch*>(rt.find("watch"));
  ASSERT_NE(watch, nullptr);
  ASSERT_FALSE(watch->cycles.empty());
  EXPECT_EQ(watch->cycles.back(), 500u);
  for (std::size_t i = 0; i < watch->cycles.size(); ++i) {
    EXPECT_TRUE(watch->cycles[i] < 100 || watch->cycles[i] >= 150) << watch->cycles[i];
    if (i > 0) {
      ASSERT_GT(watch->cycles[i], watch->cycles[i - 1]);
    }
  }
  EXPECT_EQ(watch->mismatched_cycles, 0);
  std::uint64_t missed = 0;
  for (const ComponentReport& r : rt.report())
    if (r.name == "watch") missed = r.missed_cycles;
  // Every cycle after the first it ran is either run or counted as missed.
  EXPECT_EQ(missed, 501 - watch->cycles.front() - watch->cycles.size());
  EXPECT_GE(missed, 50u);
}

// A lockstep watcher on the shared executor whose trigger inputs are one written on its own thread
// (the loop's state) and one from another participant that lags it by 200 cycles: it falls 200
// cycles behind its state input, 50 times its ring's depth (4), and still runs every cycle in
// order. With the state delivered locally into its ring (as before the fix), the ring was
// overwritten and the watcher lost most cycles; the metrics observer of the split lockstep
// deployments lost cycles so (deploy.equivalence.*.split, on a loaded machine).
TEST(Runtime, LockstepWatcherFarBehindItsLocalInputLosesNoCycle) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/lagging_watch.xml", reg);
  Runtime main_side(v.deployment, "main", reg, onDomain(84));
  Runtime side(v.deployment, "side", reg, onDomain(84));
  ASSERT_FALSE(fwtest::startTogether(main_side, side));
  ASSERT_EQ(main_side.wait(30.0), Runtime::WaitResult::kFinished) << formatReport(main_side.report());
  // The plant wrote the states of cycles 0..500, the lagging reference those of cycles 0..300.
  ASSERT_TRUE(waitFor([&] { return fwtest::lastCycle(main_side, "watch") >= 300; }, 10.0))
      << formatReport(main_side.report());
  main_side.stop();
  side.stop();
  const auto* watch = dynamic_cast<const fwtest::Watch*>(main_side.find("watch"));
  ASSERT_NE(watch, nullptr);
  ASSERT_EQ(watch->cycles.size(), 301u);
  for (std::size_t k = 0; k < watch->cycles.size(); ++k) ASSERT_EQ(watch->cycles[k], k);
  EXPECT_EQ(watch->mismatched_cycles, 0);
  for (const ComponentReport& r : main_side.report())
    if (r.name == "watch") {
      EXPECT_EQ(r.missed_cycles, 0u);
    }
}

TEST(Runtime, SwitchAtACycleBoundaryGivesOneCommandPerCycle) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/switch.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(92));
  rt.start();
  EXPECT_EQ(rt.state("ctrl_a"), LifecycleState::kActive);
  EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kInactive);
  EXPECT_FALSE(rt.requestActivate("ctrl_a"));  // already active
  EXPECT_FALSE(rt.requestActivate("nobody"));
  // Switch-group members are not handed over one lifecycle call at a time.
  EXPECT_FALSE(rt.requestActivate("ctrl_b"));
  EXPECT_FALSE(rt.requestDeactivate("ctrl_a"));
  EXPECT_EQ(rt.state("ctrl_b"), LifecycleState::kInactive);
  ASSERT_TRUE(waitFor([&] { return fwtest::lastCycle(rt, "plant") >= 2000; }, 20.0));
  // Members of a switch group change hands through requestSwitch: one atomic decision of the
  // cycle (two separate requestDeactivate/requestActivate calls could leave a cycle to neither).
  SwitchSpec spec;
  spec.activate = {"ctrl_b"};
  spec.deactivate = {"ctrl_a"};
  spec.timeout = 20.0;
  const SwitchOutcome o = rt.requestSwitch(spec);
  ASSERT_TRUE(o.done) << o.reason;
  const std::uint64_t at = o.effective_cycle;
  ASSERT_EQ(rt.wait(60.0), Runtime::WaitResult::kFinished) << rt.waitReason();
  auto* plant = dynamic_cast<fwtest::Plant*>(rt.find("plant"));
  auto* b = dynamic_cast<fwtest::Controller*>(rt.find("ctrl_b"));
  ASSERT_NE(plant, nullptr);
  ASSERT_EQ(plant->cycles_seen.size(), 6000u);
  ASSERT_LT(at, 6000u);
  for (std::size_t k = 0; k < plant->cycles_seen.size(); ++k) {
    ASSERT_EQ(plant->cycles_seen[k], k);
    ASSERT_EQ(plant->commands_per_cycle[k], 1) << "cycle " << k;
    ASSERT_EQ(plant->sources[k], k < at ? "ctrl_a" : "ctrl_b") << "cycle " << k << ", switch at " << at;
  }
  EXPECT_EQ(b->activations, 1);
  EXPECT_TRUE(b->activated_with_state);  // the inactive controller kept receiving its inputs
  EXPECT_EQ(rt.state("ctrl_a"), LifecycleState::kInactive);
  for (const ComponentReport& r : rt.report()) {
    if (r.name == "ctrl_b") {
      EXPECT_EQ(r.activations, 1u);
    }
  }
}

TEST(Runtime, PeriodicPairWithStatusTopic) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/periodic.xml", reg);

  // An independent DDS reader of the status topic.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* part = factory->create_participant(93, fdds::PARTICIPANT_QOS_DEFAULT);
  ASSERT_NE(part, nullptr);
  fdds::TypeSupport ts(new singularis::msg::ComponentStatusPubSubType());
  ASSERT_EQ(ts.register_type(part), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = part->create_topic("singularis/status", ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber* sub = part->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReader* reader = sub->create_datareader_with_profile(topic, "status");
  ASSERT_NE(reader, nullptr);

  Runtime rt(v.deployment, "main", reg, onDomain(93));
  const auto t0 = std::chrono::steady_clock::now();
  rt.start();
  ASSERT_TRUE(waitFor([&] { return rt.state("sink") == LifecycleState::kFinished; }, 20.0));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(elapsed, 0.15);  // 100 samples at 2 ms

  bool saw_source = false;
  ASSERT_TRUE(waitFor(
      [&] {
        singularis::msg::ComponentStatus s;
        fdds::SampleInfo info;
        while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
          if (info.valid_data && s.name().to_string() == "source" && s.state() == singularis::msg::COMPONENT_ACTIVE &&
              s.cycles() > 0 && s.process().to_string() == "main" && s.component_type().to_string() == "test_source")
            saw_source = true;
        }
        return saw_source;
      },
      5.0));
  rt.stop();

  auto* sink = dynamic_cast<fwtest::Sink*>(rt.find("sink"));
  ASSERT_NE(sink, nullptr);
  ASSERT_EQ(sink->cycles.size(), 100u);
  EXPECT_TRUE(sink->stamp_matches);
  std::uint64_t gaps = 0;
  for (std::size_t i = 0; i < sink->cycles.size(); ++i) {
    EXPECT_DOUBLE_EQ(sink->tau[i], 2.0 * static_cast<double>(sink->cycles[i]));  // the sample of that cycle
    if (i > 0) {
      ASSERT_GT(sink->cycles[i], sink->cycles[i - 1]);
      gaps += sink->cycles[i] - sink->cycles[i - 1] - 1;
    }
  }
  // Best effort keep-last-1: a late sink may skip a stale cycle, never reorder. How many it skips
  // depends on the machine's load (11 of 100 seen with three builds running beside ctest); the
  // bound only says that most cycles arrive; the count is checked exactly against the report below.
  EXPECT_LE(gaps, 30u);
  for (const ComponentReport& r : rt.report()) {
    if (r.name == "sink") {
      EXPECT_EQ(r.missed_cycles, gaps);
    }
    if (r.name == "source") {
      EXPECT_GE(r.cycles, 100u);
      EXPECT_GT(r.jitter_max, 0.0);
      EXPECT_LT(r.jitter_median, 0.002);
      EXPECT_GE(r.writes, 100u);
      EXPECT_EQ(r.write_failures, 0u);
    }
  }
  part->delete_contained_entities();
  factory->delete_participant(part);
}

TEST(Runtime, LoopSplitOverTwoParticipants) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/split.xml", reg);
  Runtime plant_side(v.deployment, "plant_side", reg, onDomain(94));
  Runtime control_side(v.deployment, "control_side", reg, onDomain(94));
  ASSERT_FALSE(fwtest::startTogether(plant_side, control_side));
  ASSERT_EQ(plant_side.wait(30.0), Runtime::WaitResult::kFinished);
  auto* plant = dynamic_cast<fwtest::Plant*>(plant_side.find("plant"));
  ASSERT_NE(plant, nullptr);
  const std::vector<double> expected = expectedTau0(300, 20.0, 0.001);
  ASSERT_EQ(plant->tau0.size(), 300u);
  for (std::size_t k = 0; k < 300; ++k) {
    ASSERT_EQ(plant->commands_per_cycle[k], 1) << k;
    ASSERT_DOUBLE_EQ(plant->tau0[k], expected[k]) << k;
  }
  control_side.stop();
  plant_side.stop();
}

TEST(Runtime, ThrowInConfigureStopsCleanlyAndSaysWhich) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/throws_in_configure.xml", reg);
  Runtime rt(v.deployment, "main", reg, onDomain(95));
  try {
    rt.start();
    FAIL() << "start() should have thrown";
  } catch (const RuntimeError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("throws_in_configure.xml:7:5:"), std::string::npos) << m;
    EXPECT_NE(m.find("component 'broken' (type test_thrower)"), std::string::npos) << m;
    EXPECT_NE(m.find("onConfigure failed: the URDF cannot be read"), std::string::npos) << m;
  }
  EXPECT_EQ(rt.state("broken"), LifecycleState::kError);
  rt.stop();  // idempotent after a failed start
}

TEST(Runtime, ThrowInActivateStopsCleanlyAndSaysWhich) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  std::ifstream in(path("good/throws_in_configure.xml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("value=\"configure\""), 17, "value=\"activate\"");
  ValidationResult v = validateDeploymentText(text, path("good/throws_in_activate.xml"), reg);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();
  Runtime rt(v.deployment, "main", reg, onDomain(88));
  try {
    rt.start();
    FAIL() << "start() should have thrown";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("component 'broken' (type test_thrower): onActivate failed: no initial state"),
              std::string::npos)
        << e.what();
  }
}

TEST(Runtime, UnknownProcessIsRefused) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/split.xml", reg);
  try {
    Runtime rt(v.deployment, "nowhere", reg);
    FAIL();
  } catch (const RuntimeError& e) {
    EXPECT_NE(
        std::string(e.what()).find("no process 'nowhere' in the deployment; its processes: plant_side, control_side"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace

namespace {

// The same split loop with the controller in another operating-system process: samples cross
// between processes through data-sharing (shared memory) with the shipped lockstep profiles.
TEST(Runtime, LoopSplitOverTwoOperatingSystemProcesses) {
  ComponentRegistry reg;
  fwtest::registerTestComponents(reg);
  ValidationResult v = validated("good/split.xml", reg);
  const std::string file = path("good/split.xml");
  const std::string host = FWTEST_HOST;
  std::vector<std::string> args = {host, file, "control_side", "89", "--timeout", "40"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = 0;
  ASSERT_EQ(posix_spawn(&child, host.c_str(), nullptr, nullptr, argv.data(), environ), 0);

  Runtime plant_side(v.deployment, "plant_side", reg, onDomain(89));
  plant_side.start();  // waits until the other process's writers and readers have matched
  const Runtime::WaitResult result = plant_side.wait(30.0);
  plant_side.stop();
  kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_EQ(result, Runtime::WaitResult::kFinished);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "the controller process did not stop cleanly: " << status;

  auto* plant = dynamic_cast<fwtest::Plant*>(plant_side.find("plant"));
  ASSERT_NE(plant, nullptr);
  const std::vector<double> expected = expectedTau0(300, 20.0, 0.001);
  ASSERT_EQ(plant->tau0.size(), 300u);
  for (std::size_t k = 0; k < 300; ++k) {
    ASSERT_EQ(plant->commands_per_cycle[k], 1) << k;
    ASSERT_EQ(plant->sources[k], "controller");
    ASSERT_DOUBLE_EQ(plant->tau0[k], expected[k]) << k;
  }
}

}  // namespace
