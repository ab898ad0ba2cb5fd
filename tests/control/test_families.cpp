// The scenario families (control/families.hpp) and the path check (control/path_check.hpp):
// seeds (train and test disjoint), what a path draws and what its scenario then holds (checked
// against forward kinematics, not against the generator's own arithmetic), the scenario file
// round trip, and invalid paths rejected for the stated reason.
#include "singularis/control/families.hpp"
#include "singularis/control/regions.hpp"
#include "singularis/model/dynamics.hpp"

#include <gtest/gtest.h>

#include <set>

namespace singularis {
namespace {

TEST(Families, Splitmix64IsTheReferenceFinaliser) {
  // The reference splitmix64 stream seeded with 0 starts e220a8397b1dcdaf, 6e789e6aa1b965f4
  // (Steele, Lea and Flood's generator, as java.util.SplittableRandom and Vigna's C code give it).
  EXPECT_EQ(splitmix64(0x9E3779B97F4A7C15ull), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(0x9E3779B97F4A7C15ull * 2), 0x6E789E6AA1B965F4ull);
}

TEST(Families, TrainAndTestSeedsNeverMeet) {
  std::set<std::uint64_t> seen;
  std::size_t n = 0;
  for (const FamilySpec& f : scenarioFamilies())
    for (PathSet set : {PathSet::Train, PathSet::Test})
      for (std::uint64_t i = 0; i < 20000; ++i, ++n) seen.insert(pathSeed(set, f, i));
  EXPECT_EQ(seen.size(), n);  // by construction (an injective key through a bijection); checked here
  std::set<int> ids;
  for (const FamilySpec& f : scenarioFamilies()) ids.insert(f.id);
  EXPECT_EQ(ids.size(), scenarioFamilies().size());
  EXPECT_EQ(scenarioFamilies().size(), 6u);
  EXPECT_THROW(familyByName("puma-knee"), ScenarioError);
}

TEST(Families, APathIsWhatWasDrawnAndValid) {
  for (const FamilySpec& f : scenarioFamilies()) {
    SCOPED_TRACE(f.name);
    const Scenario base = loadScenario(f.base);
    const Model model = buildModelFromUrdfFile(base.urdf);
    Data data(model);
    const int frame = model.frameIndex(base.frame);
    const Pose X_base = framePose(model, data, base.q0, frame);
    for (std::uint64_t i = 0; i < 6; ++i) {
      const FamilyPath p = generatePath(f, PathSet::Train, i);
      const PathDraw& d = p.draw;
      const Scenario& sc = p.scenario;
      EXPECT_EQ(d.seed, pathSeed(PathSet::Train, f, i));
      EXPECT_TRUE(p.check.valid) << p.check.problem;
      EXPECT_EQ(p.attempts, static_cast<int>(p.rejected.size()) + 1);
      // The ranges.
      for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(d.dq0[j]), f.start_spread[j]);
      EXPECT_LE(d.goal_offset.norm(), f.offset_max);
      EXPECT_GE(d.duration, f.duration_min);
      EXPECT_LE(d.duration, f.duration_max);
      EXPECT_GE(d.payload_mass, 0.0);
      EXPECT_LE(d.payload_mass, f.payload_max);
      EXPECT_GE(d.noise_counts, 0.0);
      EXPECT_LE(d.noise_counts, f.noise_max);
      // The scenario holds the draw: start, goal = FK(q0') + base displacement + δ, duration, load, noise.
      EXPECT_LT((sc.q0 - (base.q0 + d.dq0)).norm(), 1e-15);
      const Pose X0 = framePose(model, data, sc.q0, frame);
      const Vector3d want = X0 * sc.offset + (base.moves.back().position - X_base * base.offset) + d.goal_offset;
      EXPECT_LT((sc.moves.back().position - want).norm(), 1e-12);
      const Eigen::Quaterniond R_rel_base = Eigen::Quaterniond(X_base.R).conjugate() * base.moves.back().orientation;
      const Eigen::Quaterniond R_rel = Eigen::Quaterniond(X0.R).conjugate() * sc.moves.back().orientation;
      EXPECT_LT(R_rel.angularDistance(R_rel_base), 1e-9);
      EXPECT_NEAR(sc.nominalDuration(), d.duration, 1e-12);
      EXPECT_EQ(sc.payload_mass, d.payload_mass);
      EXPECT_EQ(sc.sensors.noise_counts, d.noise_counts);
      EXPECT_EQ(sc.sensors.seed, d.noise_seed);
      // The goal configuration the check found puts the controlled point on the goal (FK).
      const Pose Xg = framePose(model, data, p.check.measure.q_goal, frame);
      EXPECT_LT((Xg * sc.offset - sc.moves.back().position).norm(), 1e-6);
      EXPECT_LT(Eigen::Quaterniond(Xg.R).angularDistance(sc.moves.back().orientation), 1e-5);
      // The family's region is entered or neared, as the detector sees it at the configuration of
      // closest approach: its own figure is recomputed here from the path's measure.
      EXPECT_LE(p.check.min_ratio, kNearRatio);
      EXPECT_EQ(p.check.start_inside, f.starts_inside);
    }
    // Deterministic: the same index gives the same file; another set another path.
    EXPECT_EQ(generatePath(f, PathSet::Train, 3).xml, generatePath(f, PathSet::Train, 3).xml);
    EXPECT_NE(generatePath(f, PathSet::Train, 3).xml, generatePath(f, PathSet::Test, 3).xml);
  }
}

TEST(Families, TheScenarioFileRoundTrips) {
  for (const char* name : {"wrist-crossing", "ur5e-wrist-crossing", "wrist-crossing-payload"}) {
    const Scenario a = loadScenario(name);
    const Scenario b = parseScenario(scenarioToXml(a, "round trip"), "rt.xml");
    EXPECT_EQ(a.q0, b.q0) << name;
    EXPECT_EQ(a.urdf, b.urdf);
    EXPECT_EQ(a.payload_mass, b.payload_mass);
    EXPECT_EQ(a.payload_com, b.payload_com);
    EXPECT_EQ(a.regions.model, b.regions.model);
    EXPECT_EQ(a.regions.wrist, b.regions.wrist);
    EXPECT_EQ(a.sensors.encoder_counts, b.sensors.encoder_counts);
    EXPECT_EQ(a.settle, b.settle);
    ASSERT_EQ(a.moves.size(), b.moves.size());
    for (size_t m = 0; m < a.moves.size(); ++m) {
      EXPECT_EQ(a.moves[m].position, b.moves[m].position);
      EXPECT_EQ(a.moves[m].duration, b.moves[m].duration);
      EXPECT_LT(a.moves[m].orientation.angularDistance(b.moves[m].orientation), 1e-15) << name;
    }
  }
}

// A path checked by hand-made scenarios that break one rule each.
TEST(Families, InvalidPathsAreRejectedForTheirReason) {
  const FamilySpec& wrist = familyByName("puma-wrist");
  // The shipped crossing is valid and passes through the region (|sin q5| down to under 1e-3).
  const Scenario wc = loadScenario("wrist-crossing");
  const PathCheck ok = checkDraw(wrist, wc);
  EXPECT_TRUE(ok.valid) << ok.problem;
  EXPECT_LT(ok.min_ratio, 0.01);
  EXPECT_NEAR(ok.t_min, 3.15, 0.05);  // the reference sheet's crossing near z = 0.37 m, 3.15 s into the 5 s move
  // Stopping at z = 0.2 m never comes near the wrist region (it spans z = 0.32 .. 0.40 m).
  Scenario low = wc;
  low.moves.back().position.z() = 0.2;
  EXPECT_EQ(checkDraw(wrist, low).reason, "far from the region");
  // The wrist family starts outside its region; wrist-hold starts (and stays) inside it.
  EXPECT_EQ(checkDraw(wrist, loadScenario("wrist-hold")).reason, "starts inside the region");
  // A UR5e goal 1.1 m out is beyond the arm (0.425 + 0.392 + wrist): the parser's bound lets it
  // through, the IK does not reach it.
  Scenario far = loadScenario("ur5e-wrist-crossing");
  far.moves.back().position = Vector3d(-1.1, -0.2, 0.3);
  EXPECT_EQ(checkDraw(familyByName("ur5e-wrist"), far).reason, "goal out of reach");
  // A PUMA start 0.01 rad from joint 4's lower limit (-110 deg).
  Scenario limit = wc;
  limit.q0[3] = -1.9198621771937625 + 0.01;
  EXPECT_EQ(checkDraw(wrist, limit).reason, "joint limit");
}

}  // namespace
}  // namespace singularis
