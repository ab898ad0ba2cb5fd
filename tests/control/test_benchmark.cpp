// The benchmark runner's C++ API (sim/benchmark.hpp), on which the distributional claims are
// written: a record is what runSimulation gives on the path's scenario run alone (the threads do
// not change a run), the summary what summarizeLaw and the failure definition give on the records.
#include "singularis/sim/benchmark.hpp"

#include <gtest/gtest.h>

namespace singularis {
namespace {

TEST(Benchmark, TheApiRunsWhatAPathsScenarioRuns) {
  BenchmarkRequest req;
  req.families = {"ur5e-elbow"};
  req.set = PathSet::Test;
  req.first = 5, req.paths = 3;
  req.controllers = {"blend", "osc"};
  req.jobs = 2;
  const std::vector<FamilyResult> results = runBenchmark(req);
  ASSERT_EQ(results.size(), 1u);
  const FamilyResult& fr = results.front();
  ASSERT_EQ(fr.paths.size(), 3u);
  ASSERT_EQ(fr.summary.size(), 2u);
  for (size_t i = 0; i < fr.paths.size(); ++i) {
    const PathRecord& p = fr.paths[i];
    EXPECT_EQ(p.path.index, 5 + i);
    const FamilyPath alone = generatePath(familyByName("ur5e-elbow"), PathSet::Test, 5 + i);
    EXPECT_EQ(alone.xml, p.path.xml);
    for (size_t c = 0; c < req.controllers.size(); ++c) {
      const SimResult r = runSimulation(alone.scenario, req.controllers[c]);
      const Metrics& m = p.runs[c].metrics;
      EXPECT_EQ(metricsToJson(r.metrics), metricsToJson(m)) << i << " " << req.controllers[c];
      const bool fails = m.saturated_cycles > 0 || !(m.final_position_error_mm < 1.0) || !m.time_to_goal_s ||
                         p.runs[c].held_cycles > 0 || p.runs[c].cycles < p.runs[c].planned_cycles;
      EXPECT_EQ(p.runs[c].failed(), fails);
    }
  }
  for (size_t c = 0; c < req.controllers.size(); ++c) {
    const LawSummary again = summarizeLaw(req.controllers[c], fr.paths, c);
    const LawSummary& s = fr.summary[c];
    EXPECT_EQ(s.law, req.controllers[c]);
    EXPECT_EQ(s.paths, 3);
    EXPECT_EQ(s.failures, again.failures);
    int failures = 0;
    for (const PathRecord& p : fr.paths) failures += p.runs[c].failed() ? 1 : 0;
    EXPECT_EQ(s.failures, failures);
    EXPECT_DOUBLE_EQ(s.failure_rate, failures / 3.0);
    EXPECT_EQ(s.worst_step.max, again.worst_step.max);
  }
  // Nearest-rank quantiles of 1..20: p50 the 10th, p95 the 19th.
  std::vector<double> v;
  for (int k = 20; k >= 1; --k) v.push_back(k);
  const Quantiles q = quantiles(v);
  EXPECT_EQ(q.n, 20);
  EXPECT_EQ(q.p50, 10.0);
  EXPECT_EQ(q.p95, 19.0);
  EXPECT_EQ(q.max, 20.0);
  // Unknown names are refused before anything runs.
  BenchmarkRequest bad = req;
  bad.controllers = {"pid"};
  EXPECT_THROW(runBenchmark(bad), std::invalid_argument);
  bad = req;
  bad.families = {"ur5e-knee"};
  EXPECT_THROW(runBenchmark(bad), ScenarioError);
}

}  // namespace
}  // namespace singularis
