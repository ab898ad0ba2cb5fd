// Every claim docs/method.md, docs/results.md and the README make about the method, as an
// assertion (issue 21, item 6). Two kinds:
//   - on the shipped scenarios (deploy/scenarios: friction on, 4000-count encoders, the default
//     friction handling: the disturbance observer), each one deterministic run of runSimulation;
//   - distributional, on a fixed subset of the held-out benchmark's test set (paths 0-9 of each
//     family, the draw's payload and encoder noise; runBenchmark): failure counts and percentiles.
// Every bound is within 3x of the value measured (docs/method.md quotes the measured values beside
// the test's name): an upper bound at most 3x the measured value, a lower bound at least a third
// of it; a count measured as 0 is asserted 0. A claim that fails here is removed from the docs,
// not loosened here. Deterministic: the same build gives the same numbers (the benchmark's records
// do not depend on the number of threads).
#include "singularis/sim/benchmark.hpp"
#include "singularis/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

// Reached: within 1 mm, 0.5° and 1 mm/s of the goal from some time on, the final error under
// `final_mm` (3x the largest measured over the runs the claim names), and never saturated.
void expectReachesCleanly(const Metrics& m, const std::string& what, double final_mm) {
  EXPECT_TRUE(m.time_to_goal_s.has_value()) << what;
  EXPECT_LT(m.final_position_error_mm, final_mm) << what;
  EXPECT_EQ(m.saturated_cycles, 0) << what;
}
void expectReachesCleanly(const std::string& scenario, const std::string& law, double final_mm) {
  expectReachesCleanly(run(scenario, law).m, scenario + " / " + law, final_mm);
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

// ---------------------------------------------------------------------------------------------
// The shipped scenarios (docs/results-table.md; the old friction compensation's runs:
// docs/results-friction-intent.md).

TEST(Claims, OscFailsAtTheWristWhereTheWristMustTurn) {
  // 20 mm sideways and the rotating path: osc saturates (313 and 109 cycles; a 15,800 N·m step).
  EXPECT_GE(run("wrist-crossing-sideways", "osc").m.saturated_cycles, 105);
  EXPECT_GE(run("wrist-rotation", "osc").m.saturated_cycles, 37);
  EXPECT_GE(run("wrist-rotation", "osc").m.max_torque_jump, 5300.0);
  // On the paper's 1 mm path it does not saturate, but its largest step (5.5 N·m, inside the
  // region, joint 6) is 26x its floor.
  const Metrics& w = run("wrist-crossing", "osc").m;
  EXPECT_EQ(w.saturated_cycles, 0);
  EXPECT_GE(w.max_torque_jump, 10.0 * floorOf(w));
  EXPECT_GE(w.max_torque_jump, 1.85);
}

TEST(Claims, OscsWristStepIsTheSingularityNotFriction) {
  // The same paper's path without friction (measured state) and on the ideal arm (exact q, q̇):
  // osc's step inside the region stays (4.9 and 3.1 N·m, 75x and 670x their floors).
  Scenario ideal = loadScenario("wrist-crossing");
  makeIdeal(ideal);
  const Metrics mi = runSimulation(ideal, "osc").metrics;
  Scenario measured = loadScenario("wrist-crossing");
  measured.friction = false;
  const Metrics mm = runSimulation(measured, "osc").metrics;
  std::printf("osc wrist-crossing: ideal %.3g N m (floor %.3g), no friction %.3g (floor %.3g)\n", mi.max_torque_jump,
              floorOf(mi), mm.max_torque_jump, floorOf(mm));
  for (const Metrics* m : {&mi, &mm}) {
    EXPECT_EQ(m->saturated_cycles, 0);
    EXPECT_GE(m->max_torque_jump, 1.05);
    EXPECT_GE(m->max_torque_jump, 25.0 * floorOf(*m));
  }
}

TEST(Claims, NullMotionAndTheExitDampingCutTheSidewaysWristExitStep) {
  // 20 mm sideways: reduced 54.9 N·m at the exit (130x its floor), reduced-null 16.7, paper (the
  // exit damping) 0.61, blend 0.22.
  const Metrics& r = run("wrist-crossing-sideways", "reduced").m;
  const Metrics& rn = run("wrist-crossing-sideways", "reduced-null").m;
  const Metrics& p = run("wrist-crossing-sideways", "paper").m;
  const Metrics& b = run("wrist-crossing-sideways", "blend").m;
  EXPECT_GE(exitStep(r), 45.0 * floorOf(r));
  EXPECT_GE(exitStep(r), 2.0 * exitStep(rn));  // measured 3.3x
  EXPECT_GE(exitStep(rn), 9.2 * exitStep(p));  // measured 27x
  EXPECT_LE(exitStep(p), 2.2 * floorOf(p));    // measured 0.75x
  EXPECT_LE(exitStep(b), 1.6 * floorOf(b));    // measured 0.55x
  // On the paper's 1 mm path no law steps at the exit: every exit step is under half its floor
  // (the old compensation's 7.4 N·m for reduced was its Coulomb flip).
  for (const auto& law : controlLawNames()) {
    const Metrics& m = run("wrist-crossing", law).m;
    EXPECT_LE(exitStep(m), 1.4 * floorOf(m)) << law;  // measured at most 0.48x (reduced)
  }
}

TEST(Claims, TheTypeTwoNullMotionTurnsJointFourWhenThePathNeedsIt) {
  // 20 mm sideways: with null motion joint 4 turns inside the region, more than without; on
  // the paper's 1 mm path it hardly needs to. (Figures printed; docs/method.md quotes them.)
  // Without null motion it turns too (the reduced law's own joint motion), by less than half.
  const double without = joint4TurnInside(run("wrist-crossing-sideways", "reduced"));
  const double paper = joint4TurnInside(run("wrist-crossing-sideways", "paper"));
  const double blend = joint4TurnInside(run("wrist-crossing-sideways", "blend"));
  const double straight = joint4TurnInside(run("wrist-crossing", "paper"));
  std::printf("joint 4 inside the region: sideways reduced %.3g rad, paper %.3g, blend %.3g; 1 mm path paper %.3g\n",
              without, paper, blend, straight);
  // Measured: 0.086 rad without, 0.19 (paper) and 0.33 (blend) with; 0.0003 on the 1 mm path.
  EXPECT_GT(paper, without);
  EXPECT_GE(paper, 0.062);
  EXPECT_GE(blend, 0.109);
  EXPECT_GE(blend, 1.26 * without);
  EXPECT_LE(straight, 0.00086);
}

TEST(Claims, ReplanningRemovesTheElbowExitStep) {
  // The elbow retraction: every handling law leaves the region once (the old compensation's
  // 65-crossing rattle of reduced-null was its Coulomb flip); without re-planning the exit steps
  // 53 N·m (170x the floor), paper 0.86 and blend 0.92.
  for (const char* law : {"reduced-null", "paper", "blend"})
    EXPECT_EQ(run("elbow-retraction", law).m.boundary_crossings.at("elbow"), 1) << law;
  const Metrics& rn = run("elbow-retraction", "reduced-null").m;
  EXPECT_GE(exitStep(rn), 57.0 * floorOf(rn));
  for (const char* law : {"paper", "blend"}) {
    EXPECT_GE(exitStep(rn), 20.0 * exitStep(run("elbow-retraction", law).m)) << law;  // measured 58x, 62x
    // ...but neither is clean: 8.6x (blend) and 10x (paper) their floors.
    EXPECT_GE(exitStep(run("elbow-retraction", law).m), 3.0 * floorOf(run("elbow-retraction", law).m)) << law;
  }
}

TEST(Claims, WithoutFrictionHandlingTheTypeOnePotentialCannotBreakStiction) {
  // No friction handling at all (--friction-handling off): paper never leaves the elbow region
  // (175 mm short). With the disturbance observer alone (no feed-forward,
  // --friction-compensation off) it does: the observer's integral breaks stiction.
  const Scenario sc = loadScenario("elbow-retraction");
  ControllerConfig off = controllerConfigFor("paper", sc);
  ASSERT_TRUE(parseFrictionHandling("off", off.friction));
  const Metrics m = runSimulation(sc, "paper", off).metrics;
  EXPECT_EQ(m.boundary_crossings.at("elbow"), 0);
  EXPECT_GT(m.final_position_error_mm, 100.0);
  ControllerConfig observer_only = controllerConfigFor("paper", sc);
  observer_only.friction_compensation = false;
  const Metrics o = runSimulation(sc, "paper", observer_only).metrics;
  EXPECT_EQ(o.boundary_crossings.at("elbow"), 1);
  expectReachesCleanly(o, "observer only", 0.037);  // measured 0.012 mm
}

TEST(Claims, BlendReachesEveryGoalCleanly) {
  // Every shipped scenario with a move, the 1 kg payload included (worst final error 0.085 mm).
  for (const char* s : {"wrist-crossing", "wrist-crossing-sideways", "wrist-rotation", "wrist-crossing-payload",
                        "elbow-retraction", "elbow-exit-behind", "shoulder-crossing", "boundary-graze",
                        "ur5e-wrist-crossing", "ur5e-elbow-retraction", "ur5e-shoulder-crossing"})
    expectReachesCleanly(s, "blend", 0.24);
}

TEST(Claims, PaperReachesTheGoalsItIsClaimedTo) {
  for (const char* s : {"wrist-crossing", "wrist-rotation", "wrist-crossing-payload", "elbow-retraction",
                        "shoulder-crossing", "ur5e-elbow-retraction", "ur5e-shoulder-crossing"})
    expectReachesCleanly(s, "paper", 0.24);  // measured at most 0.083 mm
}

TEST(Claims, WhereThePaperFailsBlendDoesNot) {
  // 20 mm sideways: the stiff joint-4 potential saturates the arm at the entry (35 cycles, 144 N·m);
  // blend 0.65 N·m, 1.6x its floor.
  const Metrics& ps = run("wrist-crossing-sideways", "paper").m;
  EXPECT_GE(ps.saturated_cycles, 12);
  EXPECT_GE(ps.max_torque_jump, 48.0);
  const Metrics& bs = run("wrist-crossing-sideways", "blend").m;
  EXPECT_LE(bs.max_torque_jump, 3.0 * 0.65);
  EXPECT_LE(bs.max_torque_jump, 3.0 * floorOf(bs));
  // The boundary graze: switching at the boundary rattles (6 crossings) and saturates (4 cycles,
  // 829 N·m); blend 0.33 N·m, 1.6x its floor, 2 crossings.
  const Metrics& pg = run("boundary-graze", "paper").m;
  EXPECT_GE(pg.saturated_cycles, 2);
  EXPECT_GE(pg.max_torque_jump, 280.0);
  EXPECT_GE(pg.boundary_crossings.at("wrist"), 4);
  const Metrics& bg = run("boundary-graze", "blend").m;
  EXPECT_LE(bg.max_torque_jump, 0.98);
  EXPECT_EQ(bg.boundary_crossings.at("wrist"), 2);
  // Case 1: the damping takes the exit step down from reduced-null's 1,330 N·m to 11.5, but the
  // catch-up saturates (64 cycles); blend's anchored re-plan does not saturate...
  const Metrics& pc = run("elbow-exit-behind", "paper").m;
  EXPECT_GE(exitStep(run("elbow-exit-behind", "reduced-null").m), 39.0 * exitStep(pc));  // measured 116x
  EXPECT_GE(pc.saturated_cycles, 22);
  EXPECT_EQ(run("elbow-exit-behind", "blend").m.saturated_cycles, 0);
  // ...but its exit steps 32 N·m, 18x its floor (paper+anchor alone: 1.2 N·m).
  const Metrics& bc = run("elbow-exit-behind", "blend").m;
  EXPECT_GE(exitStep(bc), 6.0 * floorOf(bc));
  EXPECT_GE(exitStep(bc), 11.0);
}

TEST(Claims, TheDisturbanceObserverRemovesTheUnmodelledKilogramsStaticError) {
  // The 1 kg payload 0.1 m out on the tool axis, unmodelled: every law reaches its goal, within
  // 0.085 mm (the old compensation, without integral action: 5.5 to 6.3 mm short, no law
  // reached).
  for (const auto& law : controlLawNames()) {
    const Metrics& m = run("wrist-crossing-payload", law).m;
    EXPECT_TRUE(m.time_to_goal_s.has_value()) << law;
    EXPECT_LT(m.final_position_error_mm, 0.25) << law;
  }
}

// The friction handling's ablation on the shipped scenarios (docs/method.md, "Friction handling"):
// the old compensation (`--friction-handling intent`: Coulomb at the intended rate) against the
// default (the disturbance observer), at 0, 0.5 and 1 count of encoder noise (seed 7).
Metrics withHandling(const std::string& scenario, const std::string& law, const std::string& handling, double noise) {
  Scenario sc = loadScenario(scenario);
  sc.sensors.noise_counts = noise;
  sc.sensors.seed = 7;
  ControllerConfig cfg = controllerConfigFor(law, sc);
  EXPECT_TRUE(parseFrictionHandling(handling, cfg.friction));
  return runSimulation(sc, law, cfg).metrics;
}

TEST(Claims, TheDisturbanceObserverRemovesTheCoulombFlipsAndTheNoiseAmplification) {
  // The flips (no noise): the largest step, old → new: blend's inside the shoulder region 27.5 →
  // 2.66 N·m, paper's elbow exit 22.5 → 0.86, blend's inside the UR5e wrist 8.7 → 0.83.
  struct Case {
    const char* scenario;
    const char* law;
    double ratio;  // old / new, a third of the measured
  };
  for (const Case& c : {Case{"shoulder-crossing", "blend", 3.4}, Case{"elbow-retraction", "paper", 8.7},
                        Case{"ur5e-wrist-crossing", "blend", 3.5}}) {
    const Metrics old_h = withHandling(c.scenario, c.law, "intent", 0.0);
    const Metrics new_h = withHandling(c.scenario, c.law, "observer", 0.0);
    std::printf("%s / %s: worst step old %.3g N m (floor %.3g), new %.3g (floor %.3g)\n", c.scenario, c.law,
                old_h.max_torque_jump, floorOf(old_h), new_h.max_torque_jump, floorOf(new_h));
    EXPECT_GE(old_h.max_torque_jump, c.ratio * new_h.max_torque_jump) << c.scenario;
  }
  // The noise (blend, the wrist crossing): the old floor 0.33 → 7.7 → 13.5 N·m at 0, 0.5, 1
  // count; the new 0.21 → 0.21 → 0.25, its largest step 0.34 → 0.37 → 0.45.
  struct Noisy {
    double noise, old_floor_min, new_floor_max, new_worst_max;  // a third / 3x of the measured
  };
  for (const Noisy& n : {Noisy{0.5, 2.55, 0.63, 1.11}, Noisy{1.0, 4.5, 0.73, 1.33}}) {
    const double noise = n.noise;
    const Metrics old_h = withHandling("wrist-crossing", "blend", "intent", noise);
    const Metrics new_h = withHandling("wrist-crossing", "blend", "observer", noise);
    std::printf("wrist-crossing / blend, noise %.1f: old worst %.3g floor %.3g; new worst %.3g floor %.3g\n", noise,
                old_h.max_torque_jump, floorOf(old_h), new_h.max_torque_jump, floorOf(new_h));
    EXPECT_GE(floorOf(old_h), n.old_floor_min) << noise;
    EXPECT_LE(floorOf(new_h), n.new_floor_max) << noise;
    EXPECT_LE(new_h.max_torque_jump, n.new_worst_max) << noise;
    EXPECT_EQ(new_h.saturated_cycles, 0) << noise;
  }
}

// The ablation (docs/method.md): each of blend's changes alone, on top of the paper's law.
TEST(Claims, EachOfBlendsChangesAloneFixesItsOwnFailure) {
  // The band alone removes the boundary-graze rattle (1.27 N·m, none saturated).
  EXPECT_LE(run("boundary-graze", "paper+band").m.max_torque_jump, 3.0 * 1.27);
  EXPECT_EQ(run("boundary-graze", "paper+band").m.saturated_cycles, 0);
  EXPECT_EQ(run("boundary-graze", "paper+band").m.boundary_crossings.at("wrist"), 2);
  // The bounded servo alone removes the sideways crossing's saturation (6.2 N·m step, 7.6x floor).
  EXPECT_EQ(run("wrist-crossing-sideways", "paper+servo").m.saturated_cycles, 0);
  EXPECT_GE(run("wrist-crossing-sideways", "paper+servo").m.max_torque_jump, 2.1);
  // The anchored re-plan alone removes Case 1's saturation and halves the elbow exit step
  // (0.37 against paper's 0.86 N·m).
  EXPECT_EQ(run("elbow-exit-behind", "paper+anchor").m.saturated_cycles, 0);
  EXPECT_LE(exitStep(run("elbow-exit-behind", "paper+anchor").m), 3.6);  // measured 1.2
  EXPECT_LE(exitStep(run("elbow-retraction", "paper+anchor").m),
            exitStep(run("elbow-retraction", "paper").m) / 1.5);  // measured 2.3x
}

// The s0 sweep (docs/method.md, tools/s0_sweep.py): every threshold scaled by 0.5 .. 2.
TEST(Claims, SensitivityToTheThresholds) {
  auto scaled = [](const std::string& name, double f, const std::string& law) {
    Scenario sc = loadScenario(name);
    sc.regions.wrist *= f;
    sc.regions.elbow *= f;
    sc.regions.shoulder *= f;
    return runSimulation(sc, law).metrics;
  };
  for (const double f : {0.5, 0.75, 1.0, 1.5, 2.0}) {
    SCOPED_TRACE("s0 x " + std::to_string(f));
    // The paper's elbow exit step stands out above its floor at every s0 (5.0x to 18x).
    const Metrics pe = scaled("elbow-retraction", f, "paper");
    EXPECT_GE(exitStep(pe), 1.7 * floorOf(pe));
    if (f >= 0.75) {  // blend never saturates from 0.75 s0 up
      for (const char* s : {"wrist-crossing", "wrist-crossing-sideways", "elbow-retraction", "shoulder-crossing"})
        EXPECT_EQ(scaled(s, f, "blend").saturated_cycles, 0) << s;
    }
    // The paper's sideways crossing saturates at every s0 (92 cycles at 0.5 s0 to 14 at 2 s0).
    EXPECT_GE(scaled("wrist-crossing-sideways", f, "paper").saturated_cycles, 5);
  }
  // At 0.5 s0 the sideways crossing saturates blend too (73 cycles); at 2 s0 the shoulder path
  // saturates paper (100 cycles), not blend.
  EXPECT_GE(scaled("wrist-crossing-sideways", 0.5, "blend").saturated_cycles, 25);
  EXPECT_GE(scaled("shoulder-crossing", 2.0, "paper").saturated_cycles, 34);
  // From the shipped s0 up the elbow error grows with the region (0.9 → 1.9 → 3.5 mm, both laws).
  for (const char* law : {"paper", "blend"}) {
    double before = 0.0;
    for (const double f : {1.0, 1.5, 2.0}) {
      const double e = scaled("elbow-retraction", f, law).max_position_error_mm;
      EXPECT_GT(e, 1.3 * before) << law << " s0 x " << f;
      before = e;
    }
  }
}

// The generic (SVD) singularity model on the PUMA (docs/method.md): blend crosses the wrist with
// it, with 1 mm and with 20 mm of sideways motion.
TEST(Claims, TheGenericSingularityModelOnThePuma) {
  auto generic = [](const std::string& name, const std::string& law) {
    Scenario sc = loadScenario(name);
    sc.regions.model = SingularityModelKind::Svd;
    return runSimulation(sc, law).metrics;
  };
  for (const char* s : {"wrist-crossing", "wrist-crossing-sideways"}) {
    const Metrics m = generic(s, "blend");
    std::printf("generic model, %s / blend: final %.3g mm, worst step %.3g N m, floor %.3g, crossings %d\n", s,
                m.final_position_error_mm, m.max_torque_jump, floorOf(m), m.boundary_crossings.at("svd"));
    expectReachesCleanly(m, s, 0.22);  // measured 0.076 and 0.0083 mm
    EXPECT_EQ(m.boundary_crossings.at("svd"), 2) << s;
  }
  // Its type-1 null motion (a potential on σmin/σmax, the gain tuned for the analytic factors)
  // now carries paper out of the elbow region to its goal: with the disturbance observer's integral the
  // stiction no longer holds it (the old compensation: 0 crossings, 171 mm short).
  const Metrics e = generic("elbow-retraction", "paper");
  std::printf("generic model, elbow-retraction / paper: crossings %d, final %.3g mm, %d saturated cycles, worst step %.3g N m\n",
              e.boundary_crossings.at("svd"), e.final_position_error_mm, e.saturated_cycles, e.max_torque_jump);
  EXPECT_EQ(e.boundary_crossings.at("svd"), 1);
  EXPECT_TRUE(e.time_to_goal_s.has_value());
  EXPECT_LT(e.final_position_error_mm, 0.022);  // measured 0.0074 mm
  // ...but it saturates on the way out (110 cycles): not a clean exit.
  EXPECT_GE(e.saturated_cycles, 37);
}

// The UR5e (generic singularity model) through its wrist singularity.
TEST(Claims, OnTheUr5eWristOscAndPaperSaturateAndBlendDoesNot) {
  // osc 180 saturated cycles and 39 mm; paper 11 cycles (183 N·m); blend none, 6.1 mm at most,
  // its largest step 0.83 N·m (3.1x its floor), its exit step 0.026 N·m.
  EXPECT_GE(run("ur5e-wrist-crossing", "osc").m.saturated_cycles, 60);
  EXPECT_GE(run("ur5e-wrist-crossing", "osc").m.max_position_error_mm, 13.0);
  EXPECT_GE(run("ur5e-wrist-crossing", "paper").m.saturated_cycles, 4);
  const Metrics& b = run("ur5e-wrist-crossing", "blend").m;
  expectReachesCleanly(b, "ur5e-wrist-crossing / blend", 0.0139);  // measured 0.0046 mm
  EXPECT_LE(b.max_torque_jump, 2.49);
  EXPECT_LE(exitStep(b), 0.29 * floorOf(b));  // measured 0.098x
  EXPECT_LT(b.max_position_error_mm, run("ur5e-wrist-crossing", "paper").m.max_position_error_mm);
  EXPECT_EQ(b.boundary_crossings.at("svd"), 2);
}

// The UR5e's elbow singularity (type 1 by the generic model).
TEST(Claims, AtTheUr5eElbowOscIsBestAndTheHandlingLawsPayInError) {
  // osc 0.82 mm at most, no saturated cycle; every other law 10 mm or more; reduced-null
  // saturates (19 cycles); paper and blend reach the goal without saturating, 42 mm off the path.
  const Metrics& osc = run("ur5e-elbow-retraction", "osc").m;
  expectReachesCleanly("ur5e-elbow-retraction", "osc", 0.0098);
  EXPECT_LE(osc.max_position_error_mm, 2.45);
  for (const char* law : {"dls", "reduced", "reduced-null", "paper", "blend"})
    EXPECT_GT(run("ur5e-elbow-retraction", law).m.max_position_error_mm, 4.2 * osc.max_position_error_mm) << law;
  EXPECT_GE(run("ur5e-elbow-retraction", "reduced-null").m.saturated_cycles, 7);
  for (const char* law : {"paper", "blend"}) {
    expectReachesCleanly("ur5e-elbow-retraction", law, 0.025);
    EXPECT_GE(run("ur5e-elbow-retraction", law).m.max_position_error_mm, 14.0) << law;
  }
}

// The UR5e's shoulder singularity (c2 a2 + c23 a3 + s234 d5 = 0).
TEST(Claims, AtTheUr5eShoulderTheLawsWithoutExitHandlingStepAtTheExit) {
  // Every law reaches the goal without saturating; reduced and reduced-null step at the exit
  // (11.7 and 11.4 N·m, 127x and 125x their floors); paper's damping 0.40 (3.6x), blend 0.065
  // (0.8x).
  const char* s = "ur5e-shoulder-crossing";
  for (const auto& law : controlLawNames()) {
    expectReachesCleanly(s, law, 0.07);  // measured at most 0.023 mm
    EXPECT_EQ(run(s, law).m.boundary_crossings.at("svd"), 2) << law;
  }
  for (const char* law : {"reduced", "reduced-null"})
    EXPECT_GE(exitStep(run(s, law).m), 42.0 * floorOf(run(s, law).m)) << law;
  EXPECT_LE(exitStep(run(s, "paper").m), 10.8 * floorOf(run(s, "paper").m));
  EXPECT_LE(exitStep(run(s, "blend").m), 2.4 * floorOf(run(s, "blend").m));
}

// The velocity estimator in closed loop (paper on the wrist crossing, joints 2, 3 and 5, which
// carry the motion): the sensor chain's tracking filter's delay is the loop's 2ζ/ω ≈ 10.7 ms and
// its error once that delay is taken out a small fraction of the rates; difference + low-pass at
// the same ω lags less and is noisier. Prints the figures docs/method.md quotes.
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

// ---------------------------------------------------------------------------------------------
// The held-out benchmark, distributional (docs/method.md, "Claims on the benchmark's test set"):
// test paths 0-9 of a family (the draw's payload 0-1 kg and encoder noise 0-1 count), osc, paper
// and blend. The same runs as `singularis sim --family F --set test --paths 10 --controllers
// osc,paper,blend`.

struct Subset {
  std::map<std::string, LawSummary> law;
};
Subset subset(const std::string& family) {
  BenchmarkRequest req;
  req.families = {family};
  req.set = PathSet::Test;
  req.first = 0;
  req.paths = 10;
  req.controllers = {"osc", "paper", "blend"};
  req.jobs = 2;
  const FamilyResult r = runBenchmark(req).front();
  Subset s;
  for (const LawSummary& l : r.summary) {
    s.law[l.law] = l;
    std::printf("%s %s: failures %d/%d (saturated %d, final %d, stall %d), clean %d, worst step p50 %.3g p95 %.3g N m, "
                "worst/floor p50 %.3g p95 %.3g, max error p50 %.3g p95 %.3g mm, final p95 %.3g mm\n",
                family.c_str(), l.law.c_str(), l.failures, l.paths, l.saturated, l.final, l.stall, l.clean,
                l.worst_step.p50, l.worst_step.p95, l.worst_over_floor.p50, l.worst_over_floor.p95, l.max_error_mm.p50,
                l.max_error_mm.p95, l.final_error_mm.p95);
  }
  return s;
}

TEST(Claims, BenchmarkPumaWristBlendRarelyFailsWhereOscAndPaperSaturate) {
  const Subset s = subset("puma-wrist");
  // osc saturates on 10/10, paper on 9/10 (median worst step 133 N·m, 216x its floor); blend fails
  // on 1/10 (saturated), its median worst step 1.6x its floor, p95 3.3x.
  EXPECT_GE(s.law.at("osc").saturated, 4);
  EXPECT_GE(s.law.at("paper").saturated, 3);
  EXPECT_GE(s.law.at("paper").worst_step.p50, 44.0);
  EXPECT_LE(s.law.at("blend").failures, 3);
  EXPECT_LE(s.law.at("blend").worst_over_floor.p50, 4.8);
  EXPECT_LE(s.law.at("blend").worst_over_floor.p95, 9.9);
  EXPECT_LT(s.law.at("blend").worst_step.p95, s.law.at("paper").worst_step.p50);
}

TEST(Claims, BenchmarkPumaElbowEveryLawReachesButNoneExitsCleanly) {
  const Subset s = subset("puma-elbow");
  // No failure for any law; blend's and paper's worst steps (the exit) are 4.4x and 5.5x their
  // floors at the median: the exit of the elbow region is not clean (osc 2.2x).
  for (const char* law : {"osc", "paper", "blend"}) EXPECT_EQ(s.law.at(law).failures, 0) << law;
  EXPECT_GE(s.law.at("blend").worst_over_floor.p50, 1.5);
  EXPECT_GE(s.law.at("paper").worst_over_floor.p50, 1.85);
  EXPECT_EQ(s.law.at("blend").clean, 0);
}

TEST(Claims, BenchmarkPumaShoulderOscPaperAndBlendFailOften) {
  const Subset s = subset("puma-shoulder");
  // The shoulder family defeats osc (10/10), paper and blend (6/10; blend: 4 saturated, 5
  // stalled). (dls, not run here, fails on 1 % of the 200 test paths: docs/benchmark.md.)
  EXPECT_GE(s.law.at("osc").failures, 4);
  EXPECT_GE(s.law.at("paper").failures, 2);
  EXPECT_GE(s.law.at("blend").failures, 2);
}

TEST(Claims, BenchmarkUr5eWristBlendNeverFails) {
  const Subset s = subset("ur5e-wrist");
  // osc saturates on 7/10, paper on 9/10 (median worst step 178 N·m); blend on none, its worst
  // step at most 1.3 N·m (p95 5.3x its floor).
  EXPECT_GE(s.law.at("osc").saturated, 3);
  EXPECT_GE(s.law.at("paper").saturated, 3);
  EXPECT_EQ(s.law.at("blend").failures, 0);
  EXPECT_LE(s.law.at("blend").worst_step.max, 3.9);
  EXPECT_LE(s.law.at("blend").worst_over_floor.p95, 15.9);
}

TEST(Claims, BenchmarkUr5eElbowBlendStalls) {
  const Subset s = subset("ur5e-elbow");
  // paper fails on none; blend stalls on 4/10 (up to 83 mm from the goal: issue 21's stall);
  // osc on 1/10.
  EXPECT_EQ(s.law.at("paper").failures, 0);
  EXPECT_GE(s.law.at("blend").stall, 2);
  EXPECT_GE(s.law.at("blend").final_error_mm.max, 28.0);
  EXPECT_LE(s.law.at("osc").failures, 3);
}

TEST(Claims, BenchmarkUr5eShoulderBlendAndPaperReachAndBlendIsCleaner) {
  const Subset s = subset("ur5e-shoulder");
  // paper and blend fail on none; blend is clean on 8/10 (paper 1/10: its exit damping steps,
  // median 8.2x its floor); osc fails on 4/10.
  EXPECT_EQ(s.law.at("paper").failures, 0);
  EXPECT_EQ(s.law.at("blend").failures, 0);
  EXPECT_GE(s.law.at("blend").clean, 3);
  EXPECT_LE(s.law.at("paper").clean, 3);
  EXPECT_GE(s.law.at("paper").worst_over_floor.p50, 2.8);
  EXPECT_GE(s.law.at("osc").failures, 2);
}

}  // namespace
}  // namespace singularis
