// Every claim docs/method.md, docs/results.md and the README make about the method, as an assertion
// on the realistic scenarios (friction on, 4000-count encoders, estimated joint rates), run against
// the ODE plant through runSimulation. A claim that fails here is removed from the docs, not
// softened here. Deterministic: the same build gives the same numbers.
#include "singularis/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

namespace singularis {
namespace {

struct SimRun {
  Metrics m;
  std::vector<SimCycle> cycles;
};

// Each (scenario, controller) run once per test program.
const SimRun& run(const std::string& scenario, const std::string& law) {
  static std::map<std::string, SimRun> cache;
  const std::string key = scenario + "/" + law;
  auto it = cache.find(key);
  if (it == cache.end()) {
    SimResult r = runSimulation(loadScenario(scenario), law);
    it = cache.emplace(key, SimRun{r.metrics, std::move(r.cycles)}).first;
  }
  return it->second;
}

double exitStep(const Metrics& m) { return m.max_torque_jump_at_exit.value_or(0.0); }
double floorOf(const Metrics& m) { return m.torque_jump_noise_floor.value_or(0.0); }

// Reached: within 1 mm, 0.5° and 1 mm/s of the goal from some time on, and never saturated.
void expectReachesCleanly(const std::string& scenario, const std::string& law) {
  const Metrics& m = run(scenario, law).m;
  EXPECT_TRUE(m.time_to_goal_s.has_value()) << scenario << " / " << law;
  EXPECT_LT(m.final_position_error_mm, 1.0) << scenario << " / " << law;
  EXPECT_EQ(m.saturated_cycles, 0) << scenario << " / " << law;
}

// Joint 4's travel while the wrist region is active.
double joint4TurnInside(const SimRun& r) {
  double lo = 1e9, hi = -1e9;
  for (const SimCycle& c : r.cycles)
    if (c.sample.inside[0]) {
      lo = std::min(lo, c.sample.q[3]);
      hi = std::max(hi, c.sample.q[3]);
    }
  return hi > lo ? hi - lo : 0.0;
}

TEST(Claims, OscFailsVisiblyAtTheWristOnTheRealisticArm) {
  for (const char* s : {"wrist-crossing", "wrist-crossing-sideways", "wrist-rotation"}) {
    const Metrics& m = run(s, "osc").m;
    EXPECT_GE(m.saturated_cycles, 1) << s;
    EXPECT_GT(m.peak_torque_ratio, 1.0) << s;
  }
  EXPECT_GE(run("wrist-crossing", "osc").m.max_torque_jump, 100.0);
  EXPECT_GE(run("wrist-rotation", "osc").m.max_torque_jump, 1000.0);
}

TEST(Claims, OnAnArmWithoutFrictionOscCrossesTheWristWithoutSaturating) {
  // The same crossing on the idealised arm (no friction, exact q and q̇), and with the measured
  // state but no friction: osc crosses without saturating; the realistic arm's failure needs both.
  Scenario ideal = loadScenario("wrist-crossing");
  makeIdeal(ideal);
  const Metrics mi = runSimulation(ideal, "osc").metrics;
  EXPECT_EQ(mi.saturated_cycles, 0);
  EXPECT_LT(mi.max_torque_jump, 1.0);
  Scenario measured = loadScenario("wrist-crossing");
  measured.friction = false;
  const Metrics mm = runSimulation(measured, "osc").metrics;
  EXPECT_EQ(mm.saturated_cycles, 0);
  EXPECT_LT(mm.max_torque_jump, 5.0);
}

TEST(Claims, NullMotionCutsTheWristExitStepAboveTheNoiseFloor) {
  const Metrics& reduced = run("wrist-crossing", "reduced").m;
  const Metrics& null_motion = run("wrist-crossing", "reduced-null").m;
  EXPECT_GE(exitStep(reduced), 10.0 * exitStep(null_motion));
  EXPECT_GE(exitStep(reduced), 20.0 * floorOf(reduced));     // the step without null motion stands out...
  EXPECT_LE(exitStep(null_motion), 2.0 * floorOf(null_motion));  // ...and with it is at the noise floor
  EXPECT_LE(exitStep(run("wrist-crossing", "paper").m), 3.0 * floorOf(run("wrist-crossing", "paper").m));
  EXPECT_LE(exitStep(run("wrist-crossing", "blend").m), floorOf(run("wrist-crossing", "blend").m));
}

TEST(Claims, ReplanningStopsTheElbowRattle) {
  EXPECT_EQ(run("elbow-retraction", "paper").m.boundary_crossings.at("elbow"), 1);
  EXPECT_EQ(run("elbow-retraction", "blend").m.boundary_crossings.at("elbow"), 1);
  EXPECT_GE(run("elbow-retraction", "reduced-null").m.boundary_crossings.at("elbow"), 10);
  EXPECT_GE(exitStep(run("elbow-retraction", "reduced-null").m), 50.0);
}

TEST(Claims, WithoutNullMotionTheElbowNeverLeaves) {
  const Metrics& m = run("elbow-retraction", "reduced").m;
  EXPECT_EQ(m.boundary_crossings.at("elbow"), 0);
  EXPECT_GT(m.final_position_error_mm, 170.0);
}

TEST(Claims, WithoutFrictionCompensationTheTypeOnePotentialCannotBreakStiction) {
  const Scenario sc = loadScenario("elbow-retraction");
  ControllerConfig cfg = controllerConfigFor("paper", sc);
  cfg.friction_compensation = false;
  const Metrics m = runSimulation(sc, "paper", cfg).metrics;
  EXPECT_EQ(m.boundary_crossings.at("elbow"), 0);
  EXPECT_GT(m.final_position_error_mm, 100.0);
}

TEST(Claims, BlendReachesEveryGoalCleanly) {
  for (const char* s : {"wrist-crossing", "wrist-crossing-sideways", "wrist-rotation", "elbow-retraction",
                        "elbow-exit-behind", "shoulder-crossing", "boundary-graze", "wrist-hold"})
    expectReachesCleanly(s, "blend");
}

TEST(Claims, PaperReachesTheGoalsItIsClaimedTo) {
  for (const char* s : {"wrist-crossing", "wrist-rotation", "elbow-retraction", "shoulder-crossing", "wrist-hold"})
    expectReachesCleanly(s, "paper");
}

TEST(Claims, TheTypeTwoNullMotionTurnsJointFourWhenThePathNeedsIt) {
  // 20 mm sideways: with null motion joint 4 turns by 0.15 rad or more inside the region (paper
  // 0.19, blend 0.35), over four times what it turns without (reduced 0.035); on the paper's 1 mm
  // path it hardly needs to.
  const double without = joint4TurnInside(run("wrist-crossing-sideways", "reduced"));
  EXPECT_LE(without, 0.05);
  for (const char* law : {"paper", "blend"}) {
    EXPECT_GE(joint4TurnInside(run("wrist-crossing-sideways", law)), 0.15) << law;
    EXPECT_GE(joint4TurnInside(run("wrist-crossing-sideways", law)), 4.0 * without) << law;
  }
  EXPECT_LE(joint4TurnInside(run("wrist-crossing", "paper")), 0.01);
}

TEST(Claims, WhereThePaperFailsBlendDoesNot) {
  // 20 mm sideways: the paper's stiff joint-4 potential saturates the arm at the entry.
  const Metrics& ps = run("wrist-crossing-sideways", "paper").m;
  EXPECT_GE(ps.saturated_cycles, 10);
  EXPECT_GE(ps.max_torque_jump, 100.0);
  EXPECT_LE(run("wrist-crossing-sideways", "blend").m.max_torque_jump, 10.0);
  // The boundary graze: switching at the boundary rattles and saturates.
  const Metrics& pg = run("boundary-graze", "paper").m;
  EXPECT_GE(pg.saturated_cycles, 10);
  EXPECT_GE(pg.max_torque_jump, 500.0);
  EXPECT_LE(run("boundary-graze", "blend").m.max_torque_jump, 2.0);
  // Case 1: the damping removes the exit step (against reduced-null's), but the catch-up saturates.
  const Metrics& pc = run("elbow-exit-behind", "paper").m;
  EXPECT_LE(exitStep(pc), 10.0);
  EXPECT_GE(exitStep(run("elbow-exit-behind", "reduced-null").m), 10.0 * exitStep(pc));
  EXPECT_GE(pc.saturated_cycles, 10);
  // The elbow exit: the switch flips the Coulomb compensation of joint 1; blend's does not jump.
  EXPECT_GE(exitStep(run("elbow-retraction", "paper").m), 10.0);
  EXPECT_LE(exitStep(run("elbow-retraction", "blend").m), 1.0);
  EXPECT_LE(exitStep(run("shoulder-crossing", "blend").m), exitStep(run("shoulder-crossing", "paper").m) / 5.0);
}

TEST(Claims, AtTheElbowAndShoulderUnhandledOscIsBest) {
  for (const char* s : {"elbow-retraction", "shoulder-crossing"}) {
    const Metrics& osc = run(s, "osc").m;
    for (const auto& law : controlLawNames()) {
      if (law == "osc") continue;
      const Metrics& other = run(s, law).m;
      EXPECT_LT(osc.max_position_error_mm, other.max_position_error_mm) << s << " / " << law;
      if (other.max_torque_jump_at_exit) {  // (reduced never leaves the elbow region)
        EXPECT_LT(exitStep(osc), exitStep(other)) << s << " / " << law;
      }
    }
    EXPECT_EQ(osc.saturated_cycles, 0) << s;
  }
}

TEST(Claims, AnUnmodelledKilogramLeavesEveryLawMillimetresShort) {
  for (const auto& law : controlLawNames()) {
    const Metrics& m = run("wrist-crossing-payload", law).m;
    EXPECT_FALSE(m.time_to_goal_s.has_value()) << law;
    EXPECT_GT(m.final_position_error_mm, 4.0) << law;
    EXPECT_LT(m.final_position_error_mm, 8.0) << law;
  }
}

// The ablation (docs/method.md): each of blend's changes alone, on top of the paper's law.
TEST(Claims, EachOfBlendsChangesAloneFixesItsOwnFailure) {
  // The band alone removes the boundary-graze rattle.
  EXPECT_LE(run("boundary-graze", "paper+band").m.max_torque_jump, 2.0);
  EXPECT_EQ(run("boundary-graze", "paper+band").m.saturated_cycles, 0);
  // The bounded servo alone removes the sideways crossing's saturation (not its entry step).
  EXPECT_EQ(run("wrist-crossing-sideways", "paper+servo").m.saturated_cycles, 0);
  EXPECT_GE(run("wrist-crossing-sideways", "paper+servo").m.max_torque_jump, 20.0);
  // The anchored re-plan alone removes the elbow exit step and Case 1's saturation.
  EXPECT_LE(exitStep(run("elbow-retraction", "paper+anchor").m), 1.0);
  EXPECT_EQ(run("elbow-exit-behind", "paper+anchor").m.saturated_cycles, 0);
  // The slide alone changes nothing: the reduced law already ignores the error along the removed
  // direction; it matters only together with the band, where the full law is partly engaged.
  for (const char* s : {"wrist-crossing", "elbow-retraction", "shoulder-crossing"})
    EXPECT_NEAR(run(s, "paper+slide").m.max_position_error_mm, run(s, "paper").m.max_position_error_mm,
                1e-6 * run(s, "paper").m.max_position_error_mm)
        << s;  // (equal up to rounding: P removes u, the slide removes it again)
  // None of them alone fixes the shoulder exit step; blend (all four) cuts it over tenfold.
  for (const auto& v : ablationNames())
    EXPECT_GE(exitStep(run("shoulder-crossing", v).m), 20.0) << v;
  EXPECT_LE(exitStep(run("shoulder-crossing", "blend").m), exitStep(run("shoulder-crossing", "paper").m) / 10.0);
}

// The s0 sweep (docs/method.md, tools/s0_sweep.py): every threshold scaled by 0.5 .. 2.
TEST(Claims, SensitivityToTheThresholds) {
  const double scales[] = {0.5, 0.75, 1.0, 1.5, 2.0};
  auto scaled = [](const std::string& name, double f, const std::string& law) {
    Scenario sc = loadScenario(name);
    sc.regions.wrist *= f;
    sc.regions.elbow *= f;
    sc.regions.shoulder *= f;
    return runSimulation(sc, law).metrics;
  };
  double elbow_error_before[2] = {0.0, 0.0};
  for (const double f : scales) {
    SCOPED_TRACE("s0 x " + std::to_string(f));
    // The paper's exit step stands out at every s0 at the elbow, and up to the shipped s0 at the
    // shoulder (above it the shoulder path's own noise floor rises to the step's size).
    const Metrics pe = scaled("elbow-retraction", f, "paper");
    EXPECT_GE(exitStep(pe), 10.0 * floorOf(pe));
    if (f <= 1.0) {
      const Metrics ps = scaled("shoulder-crossing", f, "paper");
      EXPECT_GE(exitStep(ps), 10.0 * floorOf(ps));
    }
    if (f >= 0.75) {
      for (const char* s : {"wrist-crossing", "wrist-crossing-sideways", "elbow-retraction", "shoulder-crossing"})
        EXPECT_EQ(scaled(s, f, "blend").saturated_cycles, 0) << s;
    }
    int i = 0;
    for (const char* law : {"paper", "blend"}) {  // the elbow error grows with the region's size
      const double e = scaled("elbow-retraction", f, law).max_position_error_mm;
      EXPECT_GT(e, elbow_error_before[i]) << law;
      elbow_error_before[i++] = e;
    }
  }
  EXPECT_GE(scaled("wrist-crossing-sideways", 0.5, "paper").saturated_cycles, 100);
  EXPECT_GE(scaled("wrist-crossing-sideways", 0.5, "blend").saturated_cycles, 10);
  EXPECT_GE(scaled("shoulder-crossing", 2.0, "paper").saturated_cycles, 100);
}

// The generic (SVD) singularity model on the PUMA (docs/method.md): blend crosses the wrist with
// it as cleanly as with the analytic model; its type-1 null motion (on σmin/σmax, with the gain
// tuned for the analytic factors) does not carry the paper's law out of the elbow region.
TEST(Claims, TheGenericSingularityModelOnThePuma) {
  auto generic = [](const std::string& name, const std::string& law) {
    Scenario sc = loadScenario(name);
    sc.regions.model = SingularityModelKind::Svd;
    return runSimulation(sc, law).metrics;
  };
  for (const char* s : {"wrist-crossing", "wrist-crossing-sideways"}) {
    const Metrics m = generic(s, "blend");
    EXPECT_TRUE(m.time_to_goal_s.has_value()) << s;
    EXPECT_EQ(m.saturated_cycles, 0) << s;
    EXPECT_EQ(m.boundary_crossings.at("svd"), 2) << s;
  }
  const Metrics e = generic("elbow-retraction", "paper");
  EXPECT_EQ(e.boundary_crossings.at("svd"), 0);
  EXPECT_GT(e.final_position_error_mm, 100.0);
}

// The second arm (the UR5e, generic singularity model) through its wrist singularity: osc
// saturates; the paper's stiff type-2 potential saturates too; blend reaches the goal without
// saturating, its exit step under the floor outside the region (its largest step is inside the
// region, above 3x the run's floor: docs/method.md says so, and says it from the table).
TEST(Claims, OnTheUr5eWristOscAndPaperSaturateAndBlendDoesNot) {
  EXPECT_GE(run("ur5e-wrist-crossing", "osc").m.saturated_cycles, 50);
  EXPECT_GE(run("ur5e-wrist-crossing", "osc").m.max_position_error_mm, 10.0);
  EXPECT_GE(run("ur5e-wrist-crossing", "paper").m.saturated_cycles, 10);
  expectReachesCleanly("ur5e-wrist-crossing", "blend");
  const Metrics& b = run("ur5e-wrist-crossing", "blend").m;
  EXPECT_LE(exitStep(b), 1.5 * b.torque_steps.floor_outside.value_or(0.0));
  EXPECT_LT(b.max_position_error_mm, run("ur5e-wrist-crossing", "paper").m.max_position_error_mm);
  EXPECT_EQ(b.boundary_crossings.at("svd"), 2);
}

// The UR5e's elbow singularity (type 1, decided by the generic model): as on the PUMA, unhandled
// osc is best; the handling laws pay tens of millimetres; paper and blend do not saturate where
// the laws without re-planning do.
TEST(Claims, AtTheUr5eElbowOscIsBestAndTheHandlingLawsPayInError) {
  const Metrics& osc = run("ur5e-elbow-retraction", "osc").m;
  expectReachesCleanly("ur5e-elbow-retraction", "osc");
  for (const char* law : {"dls", "reduced", "reduced-null", "paper", "blend"})
    EXPECT_LT(osc.max_position_error_mm, run("ur5e-elbow-retraction", law).m.max_position_error_mm) << law;
  EXPECT_EQ(run("ur5e-elbow-retraction", "osc").m.boundary_crossings.at("svd"), 1);
  for (const char* law : {"reduced", "reduced-null"})
    EXPECT_GE(run("ur5e-elbow-retraction", law).m.saturated_cycles, 10) << law;
  for (const char* law : {"paper", "blend"}) {
    expectReachesCleanly("ur5e-elbow-retraction", law);
    EXPECT_GE(run("ur5e-elbow-retraction", law).m.max_position_error_mm, 20.0) << law;
  }
  EXPECT_LT(exitStep(run("ur5e-elbow-retraction", "blend").m), exitStep(run("ur5e-elbow-retraction", "paper").m));
}

// The UR5e's shoulder singularity (c2 a2 + c23 a3 + s234 d5 = 0, ur5e-shoulder-crossing): as at the
// PUMA's shoulder, unhandled osc has the smallest error and no saturated cycle; every law reaches
// the goal; the laws that switch at the boundary step at the exit, 10x their floor or more, and
// blend does not.
TEST(Claims, AtTheUr5eShoulderOscHasTheSmallestErrorAndTheSwitchingLawsStepAtTheExit) {
  const char* s = "ur5e-shoulder-crossing";
  const Metrics& osc = run(s, "osc").m;
  for (const auto& law : controlLawNames()) {
    expectReachesCleanly(s, law);
    EXPECT_EQ(run(s, law).m.boundary_crossings.at("svd"), 2) << law;
    if (law != "osc") {
      EXPECT_LT(osc.max_position_error_mm, run(s, law).m.max_position_error_mm) << law;
    }
  }
  for (const char* law : {"reduced", "reduced-null", "paper"})
    EXPECT_GE(exitStep(run(s, law).m), 10.0 * floorOf(run(s, law).m)) << law;
  EXPECT_LE(exitStep(run(s, "blend").m), floorOf(run(s, "blend").m));
}

// The velocity estimator in closed loop (paper on the wrist crossing, joints 2, 3 and 5, which
// carry the motion): the tracking filter's delay is the loop's 2ζ/ω ≈ 10.7 ms and its error once
// that delay is taken out a small fraction of the rates; difference + low-pass at the same ω lags
// less and is noisier. Prints the figures docs/method.md quotes.
struct EstimatorFigures {
  int lag_ms = -1;
  double rms_aligned = 1e9, rms = 0.0, peak = 0.0;
};
EstimatorFigures estimatorFigures(const std::vector<SimCycle>& cycles, int j) {
  EstimatorFigures f;
  for (int lag = 0; lag <= 30; ++lag) {
    double sq = 0.0;
    int n = 0;
    for (size_t k = static_cast<size_t>(lag); k < cycles.size(); ++k) {
      const double e = cycles[k].qd_measured[j] - cycles[k - static_cast<size_t>(lag)].sample.qd[j];
      sq += e * e;
      ++n;
    }
    const double rms = std::sqrt(sq / n);
    if (lag == 0) f.rms = rms;
    if (rms < f.rms_aligned) {
      f.rms_aligned = rms;
      f.lag_ms = lag;
    }
  }
  for (const SimCycle& c : cycles) f.peak = std::max(f.peak, std::abs(c.sample.qd[j]));
  return f;
}

TEST(Claims, TheVelocityEstimatorsDelayAndNoiseInClosedLoop) {
  const SimRun& r = run("wrist-crossing", "paper");
  Scenario sc = loadScenario("wrist-crossing");
  sc.sensors.velocity = SensorConfig::Velocity::DifferenceLowPass;
  const SimResult d = runSimulation(sc, "paper");
  for (int j : {1, 2, 4}) {
    const EstimatorFigures f = estimatorFigures(r.cycles, j), g = estimatorFigures(d.cycles, j);
    std::printf("joint %d: tracking filter delay %d ms, rms %.2g rad/s (%.2g after the delay); "
                "difference + low-pass delay %d ms, rms %.2g (%.2g after the delay); peak rate %.2g rad/s\n",
                j + 1, f.lag_ms, f.rms, f.rms_aligned, g.lag_ms, g.rms, g.rms_aligned, f.peak);
    EXPECT_GE(f.lag_ms, 8) << "joint " << j + 1;
    EXPECT_LE(f.lag_ms, 13) << "joint " << j + 1;
    EXPECT_LT(f.rms_aligned, 0.002 * f.peak) << "joint " << j + 1;  // under 0.2 % of the peak rate
    EXPECT_LT(g.lag_ms, f.lag_ms) << "joint " << j + 1;
    EXPECT_GT(g.rms_aligned, 2.0 * f.rms_aligned) << "joint " << j + 1;
  }
}

}  // namespace
}  // namespace singularis
