// Real-time discipline of the runtime, measured: in steady state, no heap allocation by a
// component's thread at all (its update(), the framework's write path down into Fast DDS, and the
// framework's loop: WaitSet wait, take_next_sample, selection, statistics) with the realtime
// profiles and deploy/profiles/no-intraprocess.xml; and no busy waiting by data-triggered
// components that have nothing to do. Its own executable: it replaces the global operator new to
// count allocations.
#include "singularis/framework/runtime.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

namespace {
// Set by a component's thread once it has run the warm-up cycles: from then on everything that
// thread allocates is counted, until the test has seen the run finish.
thread_local bool tl_warm = false;
std::atomic<bool> g_counting{true};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (tl_warm && g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace singularis::framework;
namespace msg = singularis::msg;

constexpr int kWarmup = 200;

void warmAfter(std::uint64_t cycle) noexcept {
  if (cycle >= kWarmup) tl_warm = true;
}

class ProbePlant final : public Component {
 public:
  ProbePlant() {
    declareInput(cmd_, "cmd", "command");
    declareOutput(state_, "state", "state");
  }
  void onActivate() override { state_.write(0, 0.0); }
  UpdateCode update(const CycleInfo& c) noexcept override {
    warmAfter(c.cycle);
    state_.sample().q()[0] += 1e-3 * cmd_->tau()[0];
    state_.write(c.cycle + 1, static_cast<double>(c.cycle + 1) * 1e-3);
    return c.cycle + 1 >= 3000 ? UpdateCode::kFinished : UpdateCode::kOk;
  }

 private:
  Input<msg::JointTorqueCommand> cmd_;
  Output<msg::JointState> state_;
};

class ProbeController final : public Component {
 public:
  ProbeController() {
    declareInput(state_, "state", "state");
    declareOutput(cmd_, "cmd", "command", PortOptions::commandOutput());
  }
  UpdateCode update(const CycleInfo& c) noexcept override {
    warmAfter(c.cycle);
    cmd_.sample().tau()[0] = 1.0 - state_->q()[0];
    cmd_.sample().source(name().c_str());
    return cmd_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::JointState> state_;
  Output<msg::JointTorqueCommand> cmd_;
};

const char* kDeployment = R"(<deployment domain="99" time_mode="realtime">
  <profiles file=")" FWTEST_PROFILES_DIR R"(/no-intraprocess.xml"/>
  <profiles file=")" FWTEST_PROFILES_DIR R"(/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p" participant_profile="singularis_participant">
    <component type="probe_plant" name="plant">
      <trigger inputs="cmd"/>
      <input port="cmd" topic="cmd" qos="rt_command"/>
      <output port="state" topic="state" qos="rt_state"/>
    </component>
    <component type="probe_controller" name="controller">
      <trigger inputs="state"/>
      <input port="state" topic="state" qos="rt_state"/>
      <output port="cmd" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>)";

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

TEST(Realtime, NoAllocationInUpdateAndNoBusyWaiting) {
  ComponentRegistry reg;
  singularis::robot_msgs::addTopicTypes(reg);
  reg.add<ProbePlant>("probe_plant", "");
  reg.add<ProbeController>("probe_controller", "");
  ValidationResult v = validateDeploymentText(kDeployment, "/tmp/probe.xml", reg);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();
  Runtime rt(v.deployment, "p", reg);
  rt.start();
  ASSERT_EQ(rt.wait(60.0), Runtime::WaitResult::kFinished);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "allocations by the component threads over " << 3000 - kWarmup << " cycles";

  // Both components are now idle (the plant finished, the controller waits for a state that will
  // not come): the process should sleep.
  const double before = cpuSeconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double used = cpuSeconds() - before;
  EXPECT_LT(used, 0.1) << "CPU seconds used in 0.5 s of idling";
  rt.stop();
}

}  // namespace
