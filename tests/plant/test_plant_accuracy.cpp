// Accuracy of the ODE plant against independent truths: the model's forward dynamics integrated
// with RK4, static equilibrium under the model's g(q), energy conservation, the model's A^-1 tau,
// the exact inertia of a single hinge, and the model's friction law.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "plant_test_support.hpp"
#include "singularis/plant/plant.hpp"

namespace singularis {
namespace {

using test::puma;
using test::vec;

PlantConfig passive(double dt) {
  PlantConfig c;
  c.dt = dt;
  c.friction = false;
  c.limits = false;
  return c;
}

// Free motion, zero torque, friction and limits off, from three seeded states: the largest joint
// error over 0.5 s against RK4 (h = 1e-5 s) for dt = 1, 0.5, 0.25, 0.1 ms. Prints the table.
TEST(PlantAccuracy, FreeMotionConvergesToRk4) {
  const Model& m = puma();
  const double duration = 0.5, h_ref = 1e-5, sample = 5e-5;
  const double dts[] = {1e-3, 5e-4, 2.5e-4, 1e-4};
  constexpr int kDts = 4, kPoses = 3;
  std::mt19937 rng(20240607u);
  double err[kPoses][kDts];
  double worst[kDts] = {0, 0, 0, 0};
  for (int p = 0; p < kPoses; ++p) {
    const VectorX q0 = test::randomPose(m, rng);
    const VectorX qd0 = test::randomVector(m.dof(), rng, 0.5);
    const test::Reference ref = test::rk4Reference(m, q0, qd0, duration, h_ref, sample);
    for (int k = 0; k < kDts; ++k) {
      Plant plant(m, passive(dts[k]));
      plant.reset(q0, qd0);
      const long steps = static_cast<long>(duration / dts[k] + 0.5);
      const long stride = static_cast<long>(dts[k] / sample + 0.5);
      const VectorX zero = VectorX::Zero(m.dof());
      double e = 0.0;
      for (long s = 1; s <= steps; ++s) {
        ASSERT_EQ(plant.step(zero), StepCode::kOk);
        e = std::max(e, (plant.output().q - ref.q[static_cast<size_t>(s * stride)]).cwiseAbs().maxCoeff());
      }
      err[p][k] = e;
      worst[k] = std::max(worst[k], e);
    }
  }
  std::printf("\nFree motion vs RK4 (h = 1e-5 s), zero torque, friction and limits off, 0.5 s:\n");
  std::printf("  dt (ms)   pose 1 (rad)   pose 2 (rad)   pose 3 (rad)   max (rad)   ratio to next\n");
  for (int k = 0; k < kDts; ++k) {
    std::printf("  %6.2f   %12.3e   %12.3e   %12.3e   %9.3e", dts[k] * 1e3, err[0][k], err[1][k], err[2][k], worst[k]);
    if (k + 1 < kDts) std::printf("   %6.2f (dt ratio %.1f)", worst[k] / worst[k + 1], dts[k] / dts[k + 1]);
    std::printf("\n");
  }
  // Least-squares order of log(err) against log(dt), per pose and for the maximum.
  auto order = [&](const double* e) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < kDts; ++k) {
      const double x = std::log(dts[k]), y = std::log(e[k]);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (kDts * sxy - sx * sy) / (kDts * sxx - sx * sx);
  };
  std::printf("  fitted order: pose 1 %.3f, pose 2 %.3f, pose 3 %.3f, max %.3f\n", order(err[0]), order(err[1]),
              order(err[2]), order(worst));
  for (int p = 0; p < kPoses; ++p) {
    EXPECT_GE(order(err[p]), 0.9) << "pose " << p + 1;
    for (int k = 0; k + 1 < kDts; ++k)
      EXPECT_GE(err[p][k] / err[p][k + 1], 0.9 * dts[k] / dts[k + 1]) << "pose " << p + 1 << ", dt " << dts[k];
  }
  EXPECT_LT(worst[kDts - 1], 1e-3);
}

// The model's g(q) applied every step holds the arm still: drift below 1e-4 rad over 2 s.
TEST(PlantAccuracy, GravityCompensationHolds) {
  const Model& m = puma();
  PlantConfig c = passive(1e-3);
  Data d(m);
  std::mt19937 rng(7u);
  double worst = 0.0;
  for (int p = 0; p < 3; ++p) {
    const VectorX q0 = test::randomPose(m, rng);
    Plant plant(m, c);
    plant.reset(q0, VectorX::Zero(m.dof()));
    const VectorX zero = VectorX::Zero(m.dof());
    VectorX g(m.dof());
    for (int s = 0; s < 2000; ++s) {
      inverseDynamics(m, d, plant.output().q, zero, zero, g);
      ASSERT_EQ(plant.step(g), StepCode::kOk);
    }
    worst = std::max(worst, (plant.output().q - q0).cwiseAbs().maxCoeff());
  }
  std::printf("\nGravity compensation, 3 poses, 2 s at dt = 1 ms: largest drift %.3e rad\n", worst);
  EXPECT_LT(worst, 1e-4);
}

// The passive frictionless arm conserves the model's energy (armature included) within 0.5 %
// over 2 s at dt = 1 ms; relative to the peak kinetic energy, the energy that is exchanged.
TEST(PlantAccuracy, PassiveArmConservesEnergy) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(11u);
  double worst = 0.0;
  for (int p = 0; p < 3; ++p) {
    const VectorX q0 = test::randomPose(m, rng);
    Plant plant(m, passive(1e-3));
    plant.reset(q0, VectorX::Zero(m.dof()));
    const double E0 = kineticEnergy(m, d, q0, plant.output().qd) + potentialEnergy(m, d, q0);
    double dmax = 0.0, kmax = 0.0;
    const VectorX zero = VectorX::Zero(m.dof());
    for (int s = 0; s < 2000; ++s) {
      ASSERT_EQ(plant.step(zero), StepCode::kOk);
      const VectorX& q = plant.output().q;
      const VectorX& qd = plant.output().qd;
      const double K = kineticEnergy(m, d, q, qd);
      dmax = std::max(dmax, std::abs(K + potentialEnergy(m, d, q) - E0));
      kmax = std::max(kmax, K);
    }
    std::printf("pose %d: E0 %.4f J, peak kinetic %.4f J, largest |E - E0| %.3e J (%.4f %%)\n", p + 1, E0, kmax, dmax,
                100.0 * dmax / kmax);
    ASSERT_GT(kmax, 1.0);  // the arm did move
    worst = std::max(worst, dmax / kmax);
  }
  std::printf("Energy of the passive arm over 2 s at dt = 1 ms: largest drift %.4f %% of the peak kinetic energy\n",
              100.0 * worst);
  EXPECT_LT(worst, 5e-3);
}

// A unit torque on each joint in turn, from rest (gravity off): the first step's velocity change
// over dt is the model's A^-1 e_i, armature included.
TEST(PlantAccuracy, ArmatureGivesModelAcceleration) {
  const Model& m = puma();
  PlantConfig c = passive(1e-3);
  c.gravity = false;
  Data d(m);
  std::mt19937 rng(3u);
  double worst = 0.0;
  for (int p = 0; p < 3; ++p) {
    const VectorX q0 = test::randomPose(m, rng);
    massMatrix(m, d, q0);
    const MatrixX Ainv = d.A.inverse();
    for (int j = 0; j < m.dof(); ++j) {
      Plant plant(m, c);
      plant.reset(q0, VectorX::Zero(m.dof()));
      VectorX tau = VectorX::Zero(m.dof());
      tau[j] = 1.0;
      ASSERT_EQ(plant.step(tau), StepCode::kOk);
      const VectorX acc = plant.output().qd / c.dt;
      const VectorX expected = Ainv.col(j);
      const double rel = (acc - expected).norm() / expected.norm();
      worst = std::max(worst, rel);
      EXPECT_LT(rel, 1e-2) << "pose " << p + 1 << ", joint " << j + 1;
    }
  }
  // The armature alone is what makes the PUMA's joint 1 heavy: without it the error would be large.
  std::printf("\nArmature: unit torque per joint, 3 poses: largest |qd1/dt - A^-1 e_j| / |A^-1 e_j| = %.3e\n", worst);
}

// One body on a hinge, a principal axis along the hinge, inertia I about the hinge and armature
// Ia = G^2 Jm: a unit torque gives the acceleration 1/(I + Ia), at rest and while turning. This
// pins ODE's CFM scaling (CFM/h on the diagonal, c/h on the right-hand side). With the centre of
// mass on the axis the result is exact to round-off; off the axis the hinge must also carry the
// body's centripetal and tangential force, which leaves a relative error of order 1e-10.
TEST(PlantAccuracy, SingleHingeArmatureIsExact) {
  for (double offset : {0.0, 0.1}) {
    const std::string urdf = R"(<?xml version="1.0"?>
<robot name="one" xmlns:drake="http://drake.mit.edu">
  <link name="base"/>
  <link name="rotor"><inertial><origin xyz="0 0 )" +
                             std::to_string(offset) + R"(" rpy="0.3 0 0"/><mass value="2"/>
    <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.4" iyz="0" izz="0.5"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="rotor"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 0"/><axis xyz="1 0 0"/></joint>
  <transmission name="t"><joint name="j"/><actuator name="m">
    <drake:gear_ratio value="-50"/><drake:rotor_inertia value="0.0003"/></actuator></transmission>
</robot>)";
    const Model m = buildModelFromUrdfString(urdf);
    const double I = 0.3 + 2.0 * offset * offset, Ia = 50.0 * 50.0 * 0.0003;  // about the axis: I_xx + m d^2
    for (double dt : {1e-3, 1e-4}) {
      PlantConfig c = passive(dt);
      c.gravity = false;
      Plant plant(m, c);
      plant.reset(vec({0.2}), vec({0.0}));
      double qd = 0.0, worst = 0.0;
      for (int s = 0; s < 5; ++s) {
        ASSERT_EQ(plant.step(vec({1.0})), StepCode::kOk);
        const double acc = (plant.output().qd[0] - qd) / dt;
        qd = plant.output().qd[0];
        worst = std::max(worst, std::abs(acc * (I + Ia) - 1.0));
      }
      std::printf("single hinge, COM %.1f m off the axis, dt = %g s: largest relative acceleration error %.3e\n",
                  offset, dt, worst);
      EXPECT_LT(worst, offset == 0.0 ? 1e-13 : 1e-9);
    }
  }
}

// Friction on: joints sliding under torques above breakaway accelerate as the model's
// forwardDynamics with friction says (to 1 %); a torque below breakaway does not move a joint at
// rest, one above it does.
TEST(PlantAccuracy, FrictionMatchesModel) {
  const Model& m = puma();
  PlantConfig c;
  c.limits = false;
  c.gravity = false;
  Model m0 = m;  // the reference without gravity too
  m0.gravity_W.setZero();
  Data d(m0);
  const VectorX q0 = vec({0.1, 0.4, -1.2, 0.3, 0.5, -0.2});
  const int n = m.dof();
  // Sliding: every joint moving (a joint at rest sticks, which the model's point-valued law at
  // qd = 0 does not represent), each pushed along its motion by 3x its breakaway torque.
  for (double dir : {1.0, -1.0}) {
    VectorX qd0(n), tau(n);
    for (int j = 0; j < n; ++j) {
      const Motor& mo = m.bodies[j].motor;
      const double sign = (j % 2 ? -1.0 : 1.0) * dir;
      qd0[j] = 0.5 * sign;
      tau[j] = sign * 3.0 * std::abs(mo.gear_ratio) * std::max(mo.coulomb_positive, -mo.coulomb_negative);
    }
    Plant plant(m, c);
    plant.reset(q0, qd0);
    ASSERT_EQ(plant.step(tau), StepCode::kOk);
    VectorX qdd(n);
    forwardDynamics(m0, d, q0, qd0, tau, qdd, true);
    const VectorX acc = (plant.output().qd - qd0) / c.dt;
    const double rel = (acc - qdd).norm() / qdd.norm();
    // The friction's own contribution, isolated from the O(dt) discretisation of the Coriolis
    // terms: the plant with minus without friction, from the same state and torque, against the
    // model's A^-1 tau_f(qd1) at the end-of-step rate (the plant's viscous term is backward Euler).
    PlantConfig c_off = c;
    c_off.friction = false;
    Plant frictionless(m, c_off);
    frictionless.reset(q0, qd0);
    ASSERT_EQ(frictionless.step(tau), StepCode::kOk);
    VectorX tau_f(n);
    frictionTorque(m0, plant.output().qd, tau_f);
    massMatrix(m0, d, q0);
    const VectorX df_model = d.A.inverse() * tau_f;
    const VectorX df_plant = (plant.output().qd - frictionless.output().qd) / c.dt;
    const double rel_f = (df_plant - df_model).norm() / df_model.norm();
    std::printf(
        "friction on, sliding (dir %+.0f): |qd1/dt - qdd_model| / |qdd_model| = %.3e; friction's own part vs "
        "A^-1 tau_f(qd1): %.3e\n",
        dir, rel, rel_f);
    EXPECT_LT(rel, 1e-2) << "dir " << dir;
    EXPECT_LT(rel_f, 1e-5) << "dir " << dir;
  }
  for (int j = 0; j < n; ++j) {
    const Motor& mo = m.bodies[j].motor;
    const double G = std::abs(mo.gear_ratio);
    // Stiction: from rest, 90 % of the breakaway torque in each direction leaves the arm still.
    for (double dir : {1.0, -1.0}) {
      VectorX tau = VectorX::Zero(n);
      tau[j] = dir > 0 ? 0.9 * G * mo.coulomb_positive : 0.9 * G * mo.coulomb_negative;
      Plant plant(m, c);
      plant.reset(q0, VectorX::Zero(n));
      for (int s = 0; s < 200; ++s) ASSERT_EQ(plant.step(tau), StepCode::kOk);
      // (Stiction is a velocity constraint with ODE's CFM 1e-10: qd ~ 1e-10 tau.)
      EXPECT_LT(plant.output().qd.cwiseAbs().maxCoeff(), 1e-7) << "joint " << j + 1 << " dir " << dir;
      EXPECT_LT((plant.output().q - q0).cwiseAbs().maxCoeff(), 1e-7) << "joint " << j + 1 << " dir " << dir;
      // 110 % of breakaway moves it, in the commanded direction.
      tau[j] *= 1.1 / 0.9;
      plant.reset(q0, VectorX::Zero(n));
      for (int s = 0; s < 20; ++s) ASSERT_EQ(plant.step(tau), StepCode::kOk);
      EXPECT_GT(dir * plant.output().qd[j], 0.0) << "joint " << j + 1 << " dir " << dir;
    }
  }
}

// The Coulomb active set (guessed sticking/sliding rows, verified each step) gives the solution
// of the plain bounded-row LCP: the same trajectory, through stick-slip transitions, to 1e-9 rad.
TEST(PlantAccuracy, FrictionActiveSetMatchesBoundedRows) {
  const Model& m = puma();
  const int n = m.dof();
  PlantConfig fast, plain;
  plain.friction_active_set = false;
  Plant a(m, fast), b(m, plain);
  const VectorX q0 = vec({0.1, 0.6, -1.4, 0.2, 0.7, -0.3});
  a.reset(q0, VectorX::Zero(n));
  b.reset(q0, VectorX::Zero(n));
  Data d(m);
  std::mt19937 rng(17u);
  VectorX breakaway(n);
  for (int i = 0; i < n; ++i) {
    const Motor& mo = m.bodies[i].motor;
    breakaway[i] = std::abs(mo.gear_ratio) * std::max(mo.coulomb_positive, -mo.coulomb_negative);
  }
  const VectorX zero = VectorX::Zero(n);
  double worst = 0.0;
  VectorX g(n), extra(n);
  for (int s = 0; s < 3000; ++s) {
    if (s % 100 == 0)  // a new torque around the breakaway level every 0.1 s: sticks, slips, reverses
      for (int i = 0; i < n; ++i) extra[i] = breakaway[i] * 2.0 * (2.0 * test::unit(rng) - 1.0);
    inverseDynamics(m, d, a.output().q, zero, zero, g);
    const VectorX tau = g + extra;
    a.step(tau);
    b.step(tau);
    worst = std::max(worst, (a.output().q - b.output().q).cwiseAbs().maxCoeff());
  }
  std::printf(
      "\nCoulomb active set vs bounded rows, 3 s of stick-slip: largest |q difference| %.3e rad, "
      "%llu steps recomputed\n",
      worst, static_cast<unsigned long long>(a.counters().friction_resolves));
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(a.counters().friction_resolves, 0u);
  EXPECT_EQ(b.counters().friction_resolves, 0u);
}

}  // namespace
}  // namespace singularis
