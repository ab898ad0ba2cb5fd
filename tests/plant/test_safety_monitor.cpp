// The plant's safety monitor (plant/safety.hpp): its windows against a second algorithm (a naive
// recount of the whole history at every step), the exact trip step of each check, what it does
// not judge, and the plant stopped by it under a real saturating law (gravity beyond the effort
// limit of a weakened arm).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "plant_test_support.hpp"
#include "singularis/plant/plant.hpp"
#include "singularis/plant/safety.hpp"

namespace singularis {
namespace {

using test::puma;
using test::vec;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

VectorX limits3() { return vec({100.0, 50.0, 10.0}); }

// The first step (0-based) at which any joint's count of steps beyond `ratio` x limit among the
// last `window` steps exceeds floor(share x window), recounted from the history each time.
long naiveTrip(const std::vector<VectorX>& history, const VectorX& effort, double ratio, long window, double share) {
  const long trip = static_cast<long>(std::floor(share * static_cast<double>(window)));
  for (long k = 0; k < static_cast<long>(history.size()); ++k)
    for (int j = 0; j < effort.size(); ++j) {
      long n = 0;
      for (long i = std::max(0L, k - window + 1); i <= k; ++i)
        n += std::abs(history[static_cast<std::size_t>(i)][j]) > ratio * effort[j] ? 1 : 0;
      if (n > trip) return k;
    }
  return -1;
}

TEST(SafetyMonitor, SaturationWindowTripsWhereANaiveRecountDoes) {
  // A law that bangs between the limits in runs (never saturated for long at once) and random
  // calm stretches: the window counts, not the runs.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> run(1, 120);
  for (int trial = 0; trial < 20; ++trial) {
    SafetyConfig cfg;
    cfg.saturation_time = 0.2;  // 200 steps
    cfg.share = 0.5;
    cfg.torque_ratio = 1e3;     // (the torque check out of the way)
    SafetyMonitor m(cfg, limits3(), 1e-3);
    std::vector<VectorX> history;
    bool saturated = false;
    long tripped_at = -1;
    for (long k = 0; k < 3000 && tripped_at < 0; k += 0) {
      const int len = run(rng);
      saturated = !saturated && (trial % 3 != 0 || rng() % 4 == 0);
      for (int i = 0; i < len && tripped_at < 0; ++i, ++k) {
        const VectorX tau = saturated ? vec({0.0, (k % 2 ? 1 : -1) * 51.0, 0.0}) : vec({1.0, 2.0, 3.0});
        history.push_back(tau);
        if (m.observe(tau, 1e-3 * static_cast<double>(k), kNaN) != SafetyCause::kNone) tripped_at = k;
      }
    }
    const long expected = naiveTrip(history, limits3(), 1.0, 200, 0.5);
    EXPECT_EQ(tripped_at, expected) << "trial " << trial;
    if (tripped_at >= 0) {
      EXPECT_EQ(m.finding().cause, SafetyCause::kSaturation);
      EXPECT_EQ(m.finding().joint, 1);
      EXPECT_EQ(m.finding().steps, 101u);
      EXPECT_EQ(m.finding().window, 200u);
      EXPECT_NE(m.describe().find("joint 2 saturated in 101 of the last 200 steps"), std::string::npos) << m.describe();
    }
  }
}

TEST(SafetyMonitor, TorqueFarBeyondTheLimitTripsFirstAndExactly) {
  SafetyConfig cfg;  // defaults: 10x for more than half of 0.2 s, saturation half of 1 s
  SafetyMonitor m(cfg, limits3(), 1e-3);
  // 100 steps at 11x on joint 3: not yet (100 is not more than 100); the 101st trips.
  const VectorX far = vec({0.0, 0.0, 110.0});
  for (int k = 0; k < 100; ++k) ASSERT_EQ(m.observe(far, 1e-3 * k, kNaN), SafetyCause::kNone) << k;
  EXPECT_EQ(m.observe(far, 0.1, kNaN), SafetyCause::kTorque);
  EXPECT_EQ(m.finding().joint, 2);
  EXPECT_DOUBLE_EQ(m.finding().peak, 110.0);
  EXPECT_NE(m.describe().find("joint 3 commanded more than 10 times its effort limit of 10.0 N m"), std::string::npos)
      << m.describe();
  // Once tripped it stays, whatever comes.
  EXPECT_EQ(m.observe(vec({0.0, 0.0, 0.0}), 0.2, 0.0), SafetyCause::kTorque);
}

TEST(SafetyMonitor, ShortBurstsLikeTheShippedLawsNeverTrip) {
  // The paper's law on the boundary graze (singularis sim): 93 consecutive saturated steps, 40 of
  // them beyond 20x, once. Far below half of either window.
  SafetyMonitor m(SafetyConfig{}, limits3(), 1e-3);
  for (int k = 0; k < 5000; ++k) {
    // Joint 3 (limit 10 N m): 40 steps at 42x, 53 at 1.5x.
    const double tau = (k >= 1000 && k < 1093) ? (k < 1040 ? 420.0 : 15.0) : 2.0;
    ASSERT_EQ(m.observe(vec({0.0, 0.0, tau}), 1e-3 * k, 0.001), SafetyCause::kNone) << k;
  }
  EXPECT_NEAR(m.peakSaturationShare(), 0.093, 1e-12);
  EXPECT_NEAR(m.peakTorqueShare(), 40.0 / 200.0, 1e-12);
}

TEST(SafetyMonitor, TrackingErrorMustLastWithoutABreak) {
  SafetyConfig cfg;  // 0.2 m for more than 0.05 s (50 steps)
  SafetyMonitor m(cfg, limits3(), 1e-3);
  const VectorX calm = vec({1.0, 1.0, 1.0});
  for (int rep = 0; rep < 10; ++rep) {  // 50 steps beyond, then one within: never
    for (int k = 0; k < 50; ++k) ASSERT_EQ(m.observe(calm, 0.0, 0.25), SafetyCause::kNone);
    ASSERT_EQ(m.observe(calm, 0.0, 0.1), SafetyCause::kNone);
  }
  for (int k = 0; k < 50; ++k) ASSERT_EQ(m.observe(calm, 1.0 + 1e-3 * k, 0.3), SafetyCause::kNone);
  EXPECT_EQ(m.observe(calm, 1.05, 0.3), SafetyCause::kTrackingError);
  EXPECT_DOUBLE_EQ(m.finding().since, 1.0);
  EXPECT_NE(m.describe().find("was 300.0 mm from its reference"), std::string::npos) << m.describe();
}

TEST(SafetyMonitor, NonFiniteCommandsAndUnknownErrorsAreNotJudged) {
  SafetyMonitor m(SafetyConfig{}, limits3(), 1e-3);
  for (int k = 0; k < 5000; ++k)
    ASSERT_EQ(m.observe(vec({kNaN, 1e9, 1e9}), 1e-3 * k, kNaN), SafetyCause::kNone) << k;
  EXPECT_EQ(m.peakSaturationShare(), 0.0);
  m.reset();
  EXPECT_FALSE(m.tripped());
}

TEST(SafetyMonitor, RefusesLimitsThatCannotWork) {
  SafetyConfig bad;
  bad.share = 0.0;
  EXPECT_THROW(SafetyMonitor(bad, limits3(), 1e-3), std::invalid_argument);
  EXPECT_THROW(SafetyMonitor(SafetyConfig{}, limits3(), 0.0), std::invalid_argument);
  SafetyConfig neg;
  neg.tracking_error = -1.0;
  EXPECT_THROW(SafetyMonitor(neg, limits3(), 1e-3), std::invalid_argument);
}

TEST(SafetyMonitor, APlantThatCannotHoldItselfTripsOnGravityAlone) {
  // The PUMA with joint 2's effort limit at a fifth of the gravity torque at this pose: a
  // gravity-compensating command saturates every step; the monitor trips after half its window.
  Model m = puma();
  Data d(m);
  const VectorX q = vec({0.1, 0.6, -1.4, 0.2, 0.7, -0.3});
  const VectorX zero = VectorX::Zero(m.dof());
  VectorX g(m.dof());
  inverseDynamics(m, d, q, zero, zero, g);
  ASSERT_GT(std::abs(g[1]), 10.0);
  m.bodies[1].effort = std::abs(g[1]) / 5.0;
  Plant plant(m, PlantConfig{});
  plant.reset(q, zero);
  SafetyMonitor monitor(SafetyConfig{}, m.effortLimits(), plant.config().dt);
  VectorX tau(m.dof());
  long tripped_at = -1;
  for (long k = 0; k < 3000 && tripped_at < 0; ++k) {
    inverseDynamics(m, d, plant.output().q, zero, zero, tau);
    plant.step(tau);
    if (monitor.observe(tau, plant.output().t, kNaN) != SafetyCause::kNone) tripped_at = k;
  }
  // At the earliest the 501st saturated step of the 1000-step window (joint 2 stays saturated
  // while the arm sags against its stop).
  EXPECT_GE(tripped_at, 500);
  EXPECT_LT(tripped_at, 3000);
  EXPECT_EQ(monitor.finding().joint, 1);
  EXPECT_EQ(monitor.finding().cause, SafetyCause::kSaturation);
}

}  // namespace
}  // namespace singularis
