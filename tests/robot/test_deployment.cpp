// deploy/wrist-crossing.xml, run through the framework's runtime in lockstep, computes the same
// trajectory as the direct loop of `singularis sim --scenario wrist-crossing --controller paper`.
#include "singularis/control/scenario.hpp"
#include "singularis/framework/deployment.hpp"
#include "singularis/framework/runtime.hpp"
#include "singularis/model/sensors.hpp"
#include "singularis/msg/JointState.h"
#include "singularis/robot_msgs/topic_types.hpp"
#include "singularis/plant/plant.hpp"
#include "singularis/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace singularis {
namespace {
using namespace framework;

TEST(RobotDeployment, WristCrossingLockstepMatchesTheDirectLoop) {
  ComponentRegistry registry;
  ValidateOptions vo;
  vo.plugin_path = {SINGULARIS_TEST_PLUGIN_DIR};
  ValidationResult v = validateDeployment(std::string(SINGULARIS_TEST_DATA_DIR) + "/deploy/wrist-crossing.xml", registry, vo);
  ASSERT_TRUE(v.ok()) << v.diagnostics.format();

  RuntimeOptions ro;
  ro.domain = 71;  // distinct from the other tests' domains
  Runtime rt(v.deployment, "main", registry, ro);
  rt.start();
  ASSERT_EQ(rt.wait(50.0), Runtime::WaitResult::kFinished) << formatReport(rt.report());
  EXPECT_EQ(rt.state("plant"), LifecycleState::kFinished);
  Component* plant = rt.find("plant");
  ASSERT_NE(plant, nullptr);
  PortBase* port = plant->findPort("state");
  ASSERT_NE(port, nullptr);
  ASSERT_EQ(port->direction(), PortDirection::kOutput);
  ASSERT_EQ(&port->type(), &TopicTraits<msg::JointState>::type());
  const msg::JointState last = static_cast<Output<msg::JointState>*>(port)->sample();  // the state it wrote last
  rt.stop();
  for (const ComponentReport& r : rt.report()) {
    EXPECT_EQ(r.update_errors, 0u) << r.name;
    EXPECT_EQ(r.write_failures, 0u) << r.name;
    EXPECT_EQ(r.missed_cycles, 0u) << r.name;
  }

  // The direct loop, then its commands replayed into a fresh plant for the state after the last step.
  const Scenario sc = loadScenario("wrist-crossing");
  const SimResult sim = runSimulation(sc, "paper");
  const auto cycles = static_cast<std::uint64_t>(std::lround(sc.runDuration() / sc.dt));
  ASSERT_EQ(sim.cycles.size(), cycles);
  const Model model = buildModelFromUrdfFile(sc.urdf);
  PlantConfig pcfg;
  pcfg.dt = sc.dt;
  pcfg.friction = sc.friction;
  pcfg.limits = sc.limits;
  Plant replay(model, pcfg);
  replay.reset(sc.q0, sc.qd0);
  JointSensors sensors(model, sc.sensors, sc.dt);  // the published state: the sensor chain's
  sensors.reset(replay.output().q, replay.output().qd);
  for (const SimCycle& c : sim.cycles) {
    replay.step(c.sample.tau);
    sensors.measure(replay.output().q, replay.output().qd);
  }

  EXPECT_EQ(last.stamp().cycle(), cycles);
  EXPECT_EQ(last.stamp().time(), static_cast<double>(cycles) * sc.dt);
  for (int i = 0; i < model.dof(); ++i) {
    EXPECT_NEAR(last.q()[i], sensors.q()[i], 1e-9) << "joint " << i;
    EXPECT_NEAR(last.qd()[i], sensors.qd()[i], 1e-9) << "joint " << i;
    EXPECT_NEAR(last.tau_applied()[i], replay.output().tau_applied[i], 1e-9) << "joint " << i;
  }
  // The run went through the wrist region (not a trivial run).
  int inside = 0;
  for (const SimCycle& c : sim.cycles) inside += c.sample.inside[0] ? 1 : 0;
  EXPECT_GT(inside, 0);
}

}  // namespace
}  // namespace singularis
