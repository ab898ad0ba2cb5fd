// The friction handling (friction.hpp) and the arm's joint observer, its disturbance and rate
// estimates (joint_observer.hpp), on synthetic signals with known answers: the Coulomb levels of
// the URDF, an injected disturbance torque on an analytic joint trajectory (its torque from the
// model's inverse dynamics, its rate the analytic derivative), the integral action's asymptotic
// rate derived by hand, the rate limit's bound, and encoder noise at rest.
#include "singularis/control/controller.hpp"
#include "singularis/control/friction.hpp"
#include "singularis/control/joint_observer.hpp"
#include "singularis/model/sensors.hpp"

#include "puma_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace singularis {
namespace {

using test::puma;

VectorX pose() {
  VectorX q(6);
  q << 0.2, 0.7, -2.6, 0.5, 0.8, -0.3;
  return q;
}

ModelState stateAt(const VectorX& q, const VectorX& qd) { return test::pumaStateAt(q, qd); }

// Joint 1's Coulomb level from the URDF: |G| Tc+ and |G| |Tc-| (62.6111 x 0.395, x 0.435).
double coulombPlus(int j) { return std::abs(puma().bodies[j].motor.gear_ratio) * puma().bodies[j].motor.coulomb_positive; }
double coulombMinus(int j) { return -std::abs(puma().bodies[j].motor.gear_ratio) * puma().bodies[j].motor.coulomb_negative; }

FrictionConfig preset(const char* name) {
  FrictionConfig f;
  EXPECT_TRUE(parseFrictionHandling(name, f)) << name;
  return f;
}

// The arm's observer and one controller's compensation, as the joint-state path and a controller
// run them; `applied` is the torque applied over the last interval (the plant's tau_applied).
struct Handling {
  explicit Handling(const FrictionConfig& cfg) : observer(puma(), cfg), comp(puma(), cfg), applied(VectorX::Zero(6)) {}
  JointObserver observer;
  FrictionCompensator comp;
  VectorX applied;
  // The model state as the controller sees it this cycle (after observe()).
  ModelState ms;
  // Start of a cycle at time t on the measured state: the observer's update.
  void observe(double t, const ModelState& measured) {
    ms = measured;
    observer.update(t, applied, ms);
  }
  // The rate the law damps with.
  const VectorX& rate() const { return comp.usesObservedRate(ms) ? ms.qd_observed : ms.qd; }
  // Adds the friction handling to tau (the law's torque) at time t; the result is applied.
  void compensate(double t, VectorX& tau) {
    ModelState law_state = ms;
    law_state.qd = rate();
    const Eigen::LLT<MatrixX> llt(ms.A);
    comp.compensate(t, law_state, llt, tau);
    applied = tau;
  }
};

// One cycle: the law's torque g + b + demand at the state ms, at time t; returns what the handling
// adds (the torque applied minus the law's).
VectorX cycle(Handling& h, double t, const ModelState& ms, const VectorX& demand) {
  h.observe(t, ms);
  VectorX tau = ms.g + ms.b + demand;
  const VectorX law = tau;
  h.compensate(t, tau);
  return tau - law;
}

TEST(Friction, NamesRoundTripAndBadConstantsAreRefused) {
  for (const auto& n : frictionHandlingNames()) {
    FrictionConfig f;
    ASSERT_TRUE(parseFrictionHandling(n, f)) << n;
    EXPECT_EQ(frictionHandlingName(f), n);
  }
  FrictionConfig f;
  EXPECT_FALSE(parseFrictionHandling("magic", f));
  EXPECT_EQ(frictionHandlingName(FrictionConfig{}), "observer");  // the default
  std::string error;
  EXPECT_TRUE(setFrictionConstant(f, "observer_rest_bandwidth", 40.0, error));
  EXPECT_EQ(f.observer_rest_bandwidth, 40.0);
  EXPECT_FALSE(setFrictionConstant(f, "observer_bandwidth", -1.0, error));
  EXPECT_NE(error.find("observer_bandwidth"), std::string::npos) << error;
  EXPECT_FALSE(setFrictionConstant(f, "gain", 1.0, error));
  EXPECT_NE(error.find("valid:"), std::string::npos) << error;
}

// At rest, a law whose demand on joint 1 changes sign every cycle (±1 N m: what a sign change of
// the law's acceleration, or its noise, looks like): the old compensation flips joint 1's Coulomb
// term by (nearly) the whole Tc+ + |Tc-| in one cycle; the rate-limited sign moves by at most
// 2 Tc dt / T_rev per cycle; the observer by far less than either.
TEST(Friction, TheOldCompensationFlipsWithinACycleTheNewOnesDoNot) {
  const ModelState ms = stateAt(pose(), VectorX::Zero(6));
  const double dt = 1e-3, flip = coulombPlus(0) + coulombMinus(0);  // 24.7 + 27.2 N m
  auto largestStep = [&](const char* name, double& mean_abs) {
    FrictionConfig cfg = preset(name);
    cfg.coulomb_demand_threshold = 0.01;  // the rate-limited sign follows even this small demand
    Handling fc(cfg);
    VectorX prev;
    double worst = 0.0, sum = 0.0;
    for (int k = 0; k < 400; ++k) {
      VectorX demand = VectorX::Zero(6);
      demand[0] = (k % 2 == 0 ? 1.0 : -1.0);
      const VectorX added = cycle(fc, k * dt, ms, demand);
      if (k > 0) worst = std::max(worst, std::abs(added[0] - prev[0]));
      sum += std::abs(added[0]);
      prev = added;
    }
    mean_abs = sum / 400;
    return worst;
  };
  double mean = 0.0;
  EXPECT_GT(largestStep("intent", mean), 0.9 * flip);
  const double rl = largestStep("rate-limited", mean);
  EXPECT_LE(rl, 2.0 * std::max(coulombPlus(0), coulombMinus(0)) * dt / FrictionConfig{}.coulomb_reversal_time + 1e-9);
  EXPECT_LT(largestStep("observer", mean), 0.01 * flip);
  EXPECT_LT(mean, 0.05 * flip);  // ...and does not wander: zero-mean demand, no net push
}

// At rest (stiction holds the joint: no motion whatever the torque) a constant demand c on a joint:
// the observer's measurement is m = g − (τ applied − feed-forward) = −c + d2, and its two stages
// (k = K_rest dt; the second stage takes the first's new value) give, with u = d1 − d2,
// d1 ← d1 − k (c + u), d2 ← d2 + k (1 − k) u − k² c, so u → −c (1 − k)/(2 − k) and d2 falls by
// k c/(2 − k) per cycle: the compensation −d2 grows at K_rest c/(2 − K_rest dt) per second (an
// integral action; K_rest c/2 as dt → 0) until the bound (Coulomb level + load fraction × effort)
// stops it; near a joint stop it does not grow towards the stop.
TEST(Friction, AtRestTheObserverIsABoundedIntegralOfTheDemand) {
  const FrictionConfig cfg;
  const double dt = 1e-3, c = 2.0;
  const ModelState ms = stateAt(pose(), VectorX::Zero(6));
  Handling fc(cfg);
  VectorX demand = VectorX::Zero(6);
  demand[1] = c;
  double before = 0.0, after = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const VectorX added = cycle(fc, k * dt, ms, demand);
    if (k == 300) before = added[1];
    if (k == 400) after = added[1];
  }
  const double slope = (after - before) / (100 * dt);
  const double k = cfg.observer_rest_bandwidth * dt;
  EXPECT_NEAR(slope, cfg.observer_rest_bandwidth * c / (2.0 - k), 1e-3 * cfg.observer_rest_bandwidth * c);
  // Bounded: after long enough it stops at the bound, and stays finite.
  for (int k = 401; k < 20000; ++k) cycle(fc, k * dt, ms, demand);
  const double bound = std::max(coulombPlus(1), coulombMinus(1)) + cfg.observer_load_fraction * puma().bodies[1].effort;
  EXPECT_NEAR(-fc.observer.disturbance()[1], bound, 1e-9);
  // At a joint stop: joint 2 at its lower limit, the law pushing it down: nothing is added downwards.
  VectorX q = pose();
  q[1] = puma().bodies[1].lower + 0.005;
  const ModelState at_stop = stateAt(q, VectorX::Zero(6));
  Handling fs(cfg);
  demand[1] = -c;
  for (int k = 0; k < 2000; ++k) cycle(fs, k * dt, at_stop, demand);
  EXPECT_GE(-fs.observer.disturbance()[1], 0.0);
}

// A moving arm (every joint on q = q0 + v0 t + a sin(ωt), never at rest) that receives, besides the
// torque applied, an unknown constant disturbance d: the applied torque is the model's inverse
// dynamics of the analytic trajectory minus d. The encoders quantise (4000 counts per motor turn). The
// disturbance estimate converges to d, and the rate observer's estimate to the analytic rate,
// closer than the sensor chain's tracking filter (which lags on the changing rate).
TEST(Friction, TheObserversFindAnInjectedTorqueAndTheRateOfAMovingArm) {
  const Model& m = puma();
  FrictionConfig cfg = preset("observer");
  cfg.viscous = false;  // nothing fed forward: the applied torque is exactly the test's
  JointObserver fc(m, cfg);
  VectorX applied = VectorX::Zero(6);
  SensorConfig scfg;
  JointSensors sensors(m, scfg, 1e-3);
  VectorX d(6);
  d << 12.0, -20.0, 6.0, 1.5, -1.0, 0.5;
  const VectorX q0 = pose();
  VectorX v0(6), amp(6);
  v0 << 0.3, 0.25, -0.3, 0.4, 0.35, -0.4;
  amp << 0.02, 0.02, 0.02, 0.03, 0.03, 0.03;
  const double w = 3.0, dt = 1e-3;
  Data data(m);
  double sq_obs = 0.0, sq_sensor = 0.0, peak = 0.0;
  int n = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * dt;
    VectorX q(6), qd(6), qdd(6), tau(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = q0[i] + v0[i] * t + amp[i] * std::sin(w * t);
      qd[i] = v0[i] + amp[i] * w * std::cos(w * t);
      qdd[i] = -amp[i] * w * w * std::sin(w * t);
    }
    if (k == 0)
      sensors.reset(q, qd);
    else
      sensors.measure(q, qd);
    ModelState ms = stateAt(sensors.q(), sensors.qd());
    fc.update(t, applied, ms);
    if (k >= 1000) {
      for (int i = 0; i < 6; ++i) {
        sq_obs += std::pow(fc.rate()[i] - qd[i], 2);
        sq_sensor += std::pow(sensors.qd()[i] - qd[i], 2);
        peak = std::max(peak, std::abs(qd[i]));
      }
      ++n;
    }
    // The torque that moves the true arm along the trajectory over the next interval, minus d
    // (the sample's acceleration at the interval's midpoint).
    const double tm = t + 0.5 * dt;
    VectorX qm(6), qdm(6), qddm(6);
    for (int i = 0; i < 6; ++i) {
      qm[i] = q0[i] + v0[i] * tm + amp[i] * std::sin(w * tm);
      qdm[i] = v0[i] + amp[i] * w * std::cos(w * tm);
      qddm[i] = -amp[i] * w * w * std::sin(w * tm);
    }
    inverseDynamics(m, data, qm, qdm, qddm, tau);
    applied = tau - d;
  }
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(fc.disturbance()[i], d[i], 0.02 * d.cwiseAbs().maxCoeff()) << "joint " << i + 1;
  const double rms_obs = std::sqrt(sq_obs / (6 * n)), rms_sensor = std::sqrt(sq_sensor / (6 * n));
  std::printf("rate error rms: rate observer %.3g rad/s, sensor tracking filter %.3g rad/s (peak rate %.2f)\n",
              rms_obs, rms_sensor, peak);
  EXPECT_LT(rms_obs, 0.002 * peak);
  EXPECT_LT(rms_obs, rms_sensor);
}

// Encoder noise at rest (1 count, seeded): the torque the default handling adds changes by less
// than 0.1 N m per cycle on any joint; the old compensation's changes by several N m (the law's
// acceleration noise flips its Coulomb term).
TEST(Friction, EncoderNoiseAtRestDoesNotReachTheCompensation) {
  const Model& m = puma();
  auto worstStep = [&](const char* name) {
    Handling fc(preset(name));
    SensorConfig scfg;
    scfg.noise_counts = 1.0;
    scfg.seed = 5;
    JointSensors sensors(m, scfg, 1e-3);
    const VectorX q = pose(), zero = VectorX::Zero(6);
    sensors.reset(q, zero);
    VectorX prev;
    double worst = 0.0;
    for (int k = 0; k < 3000; ++k) {
      if (k > 0) sensors.measure(q, zero);
      const ModelState ms = stateAt(sensors.q(), sensors.qd());
      // The law at rest: a stiff PD on the measured angles (Kp 400/s², Kv 40/s through A): its
      // demand carries the noise of the angles and of the rate, as the task law does.
      fc.observe(k * 1e-3, ms);
      VectorX tau = ms.g + ms.b + ms.A * (400.0 * (q - ms.q) - 40.0 * fc.rate());
      const VectorX law = tau;
      fc.compensate(k * 1e-3, tau);
      const VectorX added = tau - law;
      if (k > 100) worst = std::max(worst, (added - prev).cwiseAbs().maxCoeff());
      prev = added;
    }
    return worst;
  };
  const double ours = worstStep("observer"), old = worstStep("intent");
  std::printf("largest per-cycle change of the added torque at rest, 1 count of noise: observer %.3g N m, intent %.3g N m\n",
              ours, old);
  EXPECT_LT(ours, 0.1);
  EXPECT_GT(old, 5.0);
}

TEST(Friction, NonFiniteInputsNeverReachTheEstimates) {
  Handling fc{FrictionConfig{}};
  ModelState ms = stateAt(pose(), VectorX::Zero(6));
  VectorX demand = VectorX::Zero(6);
  demand[0] = 1.0;
  for (int k = 0; k < 50; ++k) cycle(fc, k * 1e-3, ms, demand);
  ms.q[2] = std::nan("");
  ms.qd[1] = std::numeric_limits<double>::infinity();
  fc.applied = VectorX::Constant(6, std::nan(""));
  fc.observe(0.05, ms);
  EXPECT_TRUE(fc.observer.disturbance().allFinite());
  EXPECT_TRUE(fc.ms.disturbance.allFinite());
  const ModelState good = stateAt(pose(), VectorX::Zero(6));
  const VectorX added = cycle(fc, 0.051, good, demand);
  EXPECT_TRUE(added.allFinite());
  EXPECT_TRUE(fc.observer.rate().allFinite());
  EXPECT_TRUE(fc.observer.disturbance().allFinite());
}

}  // namespace
}  // namespace singularis
