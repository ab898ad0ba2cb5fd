// Behaviour of the ODE plant at its edges: effort saturation, non-finite and missing commands,
// joint stops, angles beyond +-pi, determinism, and refusal of models it cannot simulate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "plant_test_support.hpp"
#include "singularis/plant/plant.hpp"

#include <ode/ode.h>

namespace singularis {
namespace {

using test::puma;
using test::vec;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

VectorX home() { return vec({0.1, 0.6, -1.4, 0.2, 0.7, -0.3}); }

// The hold torque computed here from the model: sat(g(q) - D qd).
VectorX expectedHold(const Model& m, const VectorX& q, const VectorX& qd, double D) {
  Data d(m);
  const VectorX zero = VectorX::Zero(m.dof());
  VectorX g(m.dof());
  inverseDynamics(m, d, q, zero, zero, g);
  VectorX tau = g - D * qd;
  for (int i = 0; i < m.dof(); ++i) tau[i] = std::clamp(tau[i], -m.bodies[i].effort, m.bodies[i].effort);
  return tau;
}

TEST(PlantSafety, TorqueSaturatesAtEffortLimitAndIsCounted) {
  const Model& m = puma();
  const int n = m.dof();
  VectorX big(n), at_limit(n);
  for (int i = 0; i < n; ++i) {
    const double sign = i % 2 ? -1.0 : 1.0;
    big[i] = sign * 2.0 * m.bodies[i].effort;
    at_limit[i] = sign * m.bodies[i].effort;
  }
  PlantConfig c;
  c.limits = false;
  Plant a(m, c), b(m, c);
  a.reset(home(), VectorX::Zero(n));
  b.reset(home(), VectorX::Zero(n));
  for (int s = 0; s < 50; ++s) {
    ASSERT_EQ(a.step(big), StepCode::kOk);
    ASSERT_EQ(b.step(at_limit), StepCode::kOk);
    ASSERT_EQ(a.output().saturated, n);
    for (int i = 0; i < n; ++i) ASSERT_EQ(a.output().tau_applied[i], at_limit[i]);
    // Clamping is the only thing that happened: the trajectory is the one of the limit torque.
    ASSERT_EQ(0, std::memcmp(a.output().q.data(), b.output().q.data(), sizeof(double) * n));
  }
  EXPECT_EQ(a.counters().saturated_steps, 50u);
  EXPECT_EQ(a.counters().saturated_joint_steps, 50u * n);
  for (int i = 0; i < n; ++i) EXPECT_EQ(a.counters().saturated_per_joint[i], 50u);
  EXPECT_EQ(b.counters().saturated_steps, 0u);
  // One joint over its limit: one joint counted.
  VectorX one = VectorX::Zero(n);
  one[3] = -1e6;
  ASSERT_EQ(b.step(one), StepCode::kOk);
  EXPECT_EQ(b.output().saturated, 1);
  EXPECT_EQ(b.output().tau_applied[3], -m.bodies[3].effort);
  EXPECT_EQ(b.counters().saturated_per_joint[3], 1u);
  EXPECT_EQ(b.counters().saturated_joint_steps, 1u);
}

TEST(PlantSafety, NonFiniteCommandIsNeverAppliedAndHolds) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig c;
  Plant plant(m, c);
  const VectorX qd0 = vec({0.3, -0.2, 0.1, 0.5, -0.4, 0.2});
  plant.reset(home(), qd0);
  int count = 0;
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int j = 0; j < n; ++j) {
      VectorX tau = VectorX::Constant(n, 1.0);
      tau[j] = bad;
      const VectorX q = plant.output().q, qd = plant.output().qd;
      ASSERT_EQ(plant.step(tau), StepCode::kHoldNonFinite);
      ++count;
      const VectorX expected = expectedHold(m, q, qd, c.hold_damping);
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(plant.output().tau_applied[i], expected[i], 1e-9 * (1 + std::abs(expected[i])));
      ASSERT_TRUE(plant.output().q.allFinite() && plant.output().qd.allFinite() &&
                  plant.output().tau_applied.allFinite());
    }
  }
  EXPECT_EQ(plant.counters().nonfinite_commands, static_cast<std::uint64_t>(count));
  EXPECT_EQ(plant.counters().hold_steps, static_cast<std::uint64_t>(count));
  // Held for 3 s of NaN commands: the arm comes to rest where it is (gravity compensated, damped).
  const VectorX nan = VectorX::Constant(n, kNaN);
  for (int s = 0; s < 3000; ++s) ASSERT_EQ(plant.step(nan), StepCode::kHoldNonFinite);
  EXPECT_LT(plant.output().qd.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((plant.output().q - home()).cwiseAbs().maxCoeff(), 0.2);
  // A command of the wrong size is held too.
  EXPECT_EQ(plant.step(VectorX::Zero(n - 1)), StepCode::kHoldBadSize);
  EXPECT_EQ(plant.counters().bad_size_commands, 1u);
}

TEST(PlantSafety, CommandTimeoutHolds) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig c;
  c.command_timeout = 0.01;  // 10 steps of 1 ms
  Plant plant(m, c);
  plant.reset(home(), VectorX::Zero(n));
  // Before any command: hold.
  ASSERT_EQ(plant.stepNoCommand(), StepCode::kHoldTimeout);
  const VectorX cmd = VectorX::Constant(n, 0.5);
  ASSERT_EQ(plant.step(cmd), StepCode::kOk);
  for (int s = 1; s <= 10; ++s) {
    ASSERT_EQ(plant.stepNoCommand(), StepCode::kRepeated) << "step " << s;
    for (int i = 0; i < n; ++i) ASSERT_EQ(plant.output().tau_applied[i], cmd[i]);
  }
  for (int s = 0; s < 5; ++s) {
    const VectorX q = plant.output().q, qd = plant.output().qd;
    ASSERT_EQ(plant.stepNoCommand(), StepCode::kHoldTimeout);
    const VectorX expected = expectedHold(m, q, qd, c.hold_damping);
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(plant.output().tau_applied[i], expected[i], 1e-9 * (1 + std::abs(expected[i])));
  }
  EXPECT_EQ(plant.counters().timeout_hold_steps, 6u);
  // A fresh command ends the hold; stepHold() holds on request.
  ASSERT_EQ(plant.step(cmd), StepCode::kOk);
  ASSERT_EQ(plant.stepNoCommand(), StepCode::kRepeated);
  ASSERT_EQ(plant.stepHold(), StepCode::kHoldRequested);
  EXPECT_EQ(plant.counters().requested_hold_steps, 1u);
  EXPECT_EQ(plant.counters().hold_steps, 7u);
  EXPECT_EQ(plant.output().step, 20u);
  EXPECT_DOUBLE_EQ(plant.output().t, 20 * c.dt);
}

// Each joint pushed into each of its stops stops there: never more than 0.01 rad beyond it, and at
// rest on it (within 1e-3 rad) after 1 s. Joints 2, 3 and 6 have stops beyond +-pi.
TEST(PlantSafety, JointsStopAtTheirLimits) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig c;
  c.friction = false;
  c.gravity = false;
  for (int j = 0; j < n; ++j) {
    const Body& b = m.bodies[j];
    for (double dir : {1.0, -1.0}) {
      const double stop = dir > 0 ? b.upper : b.lower;
      VectorX q0 = home();
      q0[j] = stop - dir * 0.3;
      VectorX tau = VectorX::Zero(n);
      tau[j] = dir * 0.2 * b.effort;
      Plant plant(m, c);
      plant.reset(q0, VectorX::Zero(n));
      double beyond = 0.0;
      bool reached = false;
      for (int s = 0; s < 1000; ++s) {
        ASSERT_EQ(plant.step(tau), StepCode::kOk);
        const double e = dir * (plant.output().q[j] - stop);
        beyond = std::max(beyond, e);
        reached = reached || e > -1e-3;
      }
      EXPECT_TRUE(reached) << "joint " << j + 1 << " never reached " << stop;
      EXPECT_LT(beyond, 1e-2) << "joint " << j + 1 << " dir " << dir;
      EXPECT_NEAR(plant.output().q[j], stop, 1e-3) << "joint " << j + 1 << " dir " << dir;
      EXPECT_LT(std::abs(plant.output().qd[j]), 1e-3) << "joint " << j + 1 << " dir " << dir;
    }
  }
}

// With limits off, joint 6 turns through several revolutions and q stays continuous: its
// increments are h times the reported rate (semi-implicit Euler) and it passes +-pi and 2 pi.
TEST(PlantSafety, AnglesAreUnwrapped) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig c;
  c.limits = false;
  c.friction = false;
  c.gravity = false;
  Plant plant(m, c);
  plant.reset(home(), VectorX::Zero(n));
  VectorX tau = VectorX::Zero(n);
  tau[5] = 5.0;
  double q_prev = plant.output().q[5], worst = 0.0;
  for (int s = 0; s < 1500; ++s) {
    ASSERT_EQ(plant.step(tau), StepCode::kOk);
    const double q = plant.output().q[5];
    worst = std::max(worst, std::abs(q - q_prev - c.dt * plant.output().qd[5]));
    q_prev = q;
  }
  EXPECT_GT(plant.output().q[5], home()[5] + 4.0 * 3.14159265358979);
  EXPECT_LT(worst, 1e-9);
}

TEST(PlantSafety, SameInputsGiveBitIdenticalOutputs) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig c;  // friction, limits and gravity on: every row in play
  auto run = [&](Plant& plant, std::vector<double>& trace) {
    std::mt19937 rng(99u);
    plant.reset(home(), vec({0.2, -0.1, 0.3, -0.5, 0.4, 1.0}));
    for (int s = 0; s < 2000; ++s) {
      const VectorX tau = test::randomVector(n, rng, 60.0);
      plant.step(tau);
      for (int i = 0; i < n; ++i) {
        trace.push_back(plant.output().q[i]);
        trace.push_back(plant.output().qd[i]);
        trace.push_back(plant.output().tau_applied[i]);
      }
    }
  };
  Plant a(m, c), b(m, c);
  std::vector<double> ta, tb, ta2;
  run(a, ta);
  run(b, tb);
  run(a, ta2);  // after a reset of the same plant
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(ta.data(), ta2.data(), ta.size() * sizeof(double)));
  EXPECT_GT(a.counters().saturated_steps, 0u);
}

// Small URDFs the plant must refuse, naming the link.
std::string twoLinkUrdf(const std::string& link2_inertial) {
  return R"(<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="lower">)" +
         link2_inertial + R"(</link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>)";
}

std::string inertial(const std::string& mass, const std::string& ixx, const std::string& ixy = "0") {
  return R"(<inertial><origin xyz="0 0 0.1"/><mass value=")" + mass + R"("/><inertia ixx=")" + ixx + R"(" ixy=")" +
         ixy + R"(" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>)";
}

// Refused by the plant, or already by the model library's physical checks of the URDF.
void expectRefused(const std::string& urdf, const std::string& must_name, const std::string& must_say) {
  std::string msg;
  try {
    const Model model = buildModelFromUrdfString(urdf);
    Plant plant(model);
    FAIL() << "accepted a model it should refuse (" << must_say << ")";
  } catch (const PlantError& e) {
    msg = e.what();
  } catch (const ModelError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(must_name), std::string::npos) << msg;
  EXPECT_NE(msg.find(must_say), std::string::npos) << msg;
}

// The plant's own checks, for a model made in code (the URDF loader refuses these already).
TEST(PlantRefusal, ABodyWithoutMassOrWithASingularInertiaMadeInCode) {
  Model m = buildModelFromUrdfString(twoLinkUrdf(inertial("0.5", "0.01")));
  m.bodies[1].mass = 0.0;
  EXPECT_THROW(Plant p(m), PlantError);
  m = buildModelFromUrdfString(twoLinkUrdf(inertial("0.5", "0.01")));
  m.bodies[1].inertia_com(0, 0) = 0.0;
  EXPECT_THROW(Plant p(m), PlantError);
}

// What used to end the process with SIGABRT inside ODE (a link of 1e30 kg made in code, past the
// URDF loader's ranges): refused by the plant's own ranges, and Plant::check (what validate runs)
// refuses the same without ODE.
TEST(PlantRefusal, AbsurdBodiesMadeInCodeAreRefusedBeforeOdeSeesThem) {
  const Model good = buildModelFromUrdfString(twoLinkUrdf(inertial("0.5", "0.01")));
  EXPECT_NO_THROW(Plant::check(good, PlantConfig()));
  auto refused = [&](Model m, const std::string& must_say) {
    EXPECT_THROW(Plant::check(m, PlantConfig()), PlantError) << must_say;
    try {
      Plant p(m);
      ADD_FAILURE() << "accepted: " << must_say;
    } catch (const PlantError& e) {
      EXPECT_NE(std::string(e.what()).find(must_say), std::string::npos) << e.what();
    }
  };
  Model m = good;
  m.bodies[1].mass = 1e30;
  refused(m, "expected at most 20000 kg");
  m = good;
  m.bodies[1].com = Vector3d(1e6, 0, 0);
  refused(m, "centre of mass 1e+06 m from the joint");
  m = good;
  m.bodies[1].inertia_com = Matrix3d::Identity() * 1e9;
  refused(m, "radii of gyration");
  m = good;
  m.bodies[0].effort = 1e12;
  refused(m, "effort limit 1e+12 N m");
  m = good;
  m.bodies[1].X_PJ.p = Vector3d(0, 0, 500);
  refused(m, "origin 500 m from its parent");
}

// ODE's error and debug handlers, which would abort the process, throw instead (from any ODE
// call, once a plant was built in the process).
TEST(PlantRefusal, OdeInternalErrorsThrowInsteadOfAborting) {
  const Plant p(puma());
  const std::uint64_t before = Plant::odeErrorCount();
  EXPECT_THROW(dDebug(1, "a test of the debug handler (%d)", 7), PlantError);
  EXPECT_THROW(dError(2, "a test of the error handler"), PlantError);
  EXPECT_EQ(Plant::odeErrorCount(), before + 2);
  try {
    dDebug(3, "assertion %s failed", "x");
  } catch (const PlantError& e) {
    EXPECT_EQ(std::string(e.what()), "ODE internal error 3: assertion x failed");
  }
}

TEST(PlantRefusal, ModelsThePlantCannotSimulate) {
  EXPECT_NO_THROW({ Plant p(buildModelFromUrdfString(twoLinkUrdf(inertial("0.5", "0.01")))); });
  expectRefused(twoLinkUrdf(""), "link 'lower'", "no <inertial>");
  expectRefused(twoLinkUrdf(inertial("0", "0.01")), "link 'lower'", "mass");
  expectRefused(twoLinkUrdf(inertial("-2", "0.01")), "link 'lower'", "mass");
  expectRefused(twoLinkUrdf(inertial("0.5", "-0.01")), "link 'lower'", "positive definite");
  expectRefused(twoLinkUrdf(inertial("0.5", "0.01", "0.02")), "link 'lower'", "positive definite");
  expectRefused(twoLinkUrdf(inertial("0.5", "0")), "link 'lower'", "positive definite");
}

TEST(PlantRefusal, UnsupportedJointTypeIsRefusedByTheModelNamingTheJoint) {
  std::string urdf = twoLinkUrdf(inertial("0.5", "0.01"));
  urdf.replace(urdf.find("\"elbow\" type=\"revolute\""), 23, "\"elbow\" type=\"prismatic\"");
  try {
    const Model model = buildModelFromUrdfString(urdf);
    Plant plant(model);
    FAIL() << "a prismatic joint was accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("elbow"), std::string::npos) << e.what();
  }
}

TEST(PlantRefusal, BadConfigurationAndResetState) {
  const Model& m = puma();
  const int n = m.dof();
  auto refusedConfig = [&](PlantConfig c, const std::string& must_say) {
    try {
      Plant p(m, c);
      ADD_FAILURE() << "accepted a bad configuration (" << must_say << ")";
    } catch (const PlantError& e) {
      EXPECT_NE(std::string(e.what()).find(must_say), std::string::npos) << e.what();
    }
  };
  PlantConfig c;
  c.dt = 0.0;
  refusedConfig(c, "dt");
  c.dt = kNaN;
  refusedConfig(c, "dt");
  c = PlantConfig();
  c.hold_damping = -1.0;
  refusedConfig(c, "hold_damping");
  c.hold_damping = 1e6;  // unstable as explicit damping at dt = 1 ms
  refusedConfig(c, "hold_damping");
  c = PlantConfig();
  c.command_timeout = kNaN;
  refusedConfig(c, "command_timeout");

  Plant plant(m);
  auto refusedReset = [&](const VectorX& q, const VectorX& qd, const std::string& must_say) {
    try {
      plant.reset(q, qd);
      ADD_FAILURE() << "accepted a bad reset (" << must_say << ")";
    } catch (const PlantError& e) {
      EXPECT_NE(std::string(e.what()).find(must_say), std::string::npos) << e.what();
    }
  };
  VectorX q = home();
  q[1] = 4.5;  // joint2 upper limit is 3.93 rad
  refusedReset(q, VectorX::Zero(n), "joint2");
  q = home();
  q[4] = kNaN;
  refusedReset(q, VectorX::Zero(n), "joint5");
  refusedReset(VectorX::Zero(n - 1), VectorX::Zero(n), "expected 6");
  // After a refused reset the plant still steps from its last valid state.
  EXPECT_EQ(plant.step(VectorX::Zero(n)), StepCode::kOk);
  EXPECT_TRUE(plant.output().q.allFinite());
}

}  // namespace
}  // namespace singularis
