// The held-out benchmark: a scenario family's paths (control/families.hpp) against control laws,
// run in parallel against the ODE plant, with per-law distributions (docs/method.md, "The held-out
// benchmark"; `singularis sim --family`).
//
// A run fails when any of these holds (each counted on its own):
//   saturated   some cycle commanded a torque above a joint's effort limit (saturated_cycles > 0);
//   final       the final position error is 1 mm or more;
//   stall       it never settles: no time to goal (within 1 mm, 0.5° and 1 mm/s of the goal from
//               some cycle to the end of the run);
//   non_finite  the law produced a non-finite torque in some cycle (the controller held the arm),
//               the plant faulted (the run ended early) or a metric is not finite.
// Separately, its torque steps are clean when the largest step anywhere is within
// kCleanStepMultiple (3) times the run's noise floor (metrics.hpp, TorqueSteps).
// Percentiles are nearest-rank: p(q) of n values is the ceil(q n)-th smallest.
#pragma once

#include "singularis/control/families.hpp"
#include "singularis/sim/simulation.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace singularis {

struct BenchmarkRequest {
  std::vector<std::string> families;     // names (control/families.hpp)
  PathSet set = PathSet::Test;
  std::uint64_t first = 0;               // paths first .. first + paths − 1 of the set
  int paths = 200;
  std::vector<std::string> controllers;  // law or ablation names
  int jobs = 1;                          // worker threads
  // Applied to every generated scenario before it runs (e.g. a fixed noise): optional.
  std::function<void(Scenario&)> conditions;
  // The controller of a run (default controllerConfigFor(law, scenario)): optional.
  std::function<ControllerConfig(const std::string& law, const Scenario&)> config;
};

// One path against one law.
struct RunOutcome {
  Metrics metrics;
  long cycles = 0, planned_cycles = 0;  // run / planned (fewer: the plant faulted)
  long held_cycles = 0;                 // cycles whose law produced a non-finite torque
  bool entered = false;                 // the run was inside the family's region at some cycle
  bool saturated = false, final = false, stall = false, non_finite = false;
  bool failed() const { return saturated || final || stall || non_finite; }
  double wall_seconds = 0.0;
};
// The failure criteria above, from one run; `region`: the family's, `start_inside`: whether the
// path starts in it (entered: it did, or the run crossed its boundary).
RunOutcome evaluateRun(const SimResult& r, const Scenario& sc, const std::string& region, bool start_inside);

struct PathRecord {
  FamilyPath path;
  std::vector<RunOutcome> runs;  // one per controller, in the request's order
};

struct Quantiles {
  int n = 0;  // values (0: none, the others 0)
  double p50 = 0.0, p95 = 0.0, max = 0.0;
};
Quantiles quantiles(std::vector<double> v);

struct LawSummary {
  std::string law;
  int paths = 0, failures = 0;
  double failure_rate = 0.0;
  int saturated = 0, final = 0, stall = 0, non_finite = 0;  // paths failing each criterion
  int clean = 0;                                            // paths whose steps are clean
  int entered = 0;                                          // paths whose run entered the region
  Quantiles final_error_mm, max_error_mm, saturated_cycles, worst_step, floor, worst_over_floor,
      time_to_goal_s;  // time to goal over the paths that reach it
  std::map<std::string, int> worst_where;  // where each path's largest step was ("inside", "exit", ...)
  std::uint64_t worst_path = 0;            // the path with the largest step, and that step
  TorqueStep worst_path_step;
};
LawSummary summarizeLaw(const std::string& law, const std::vector<PathRecord>& paths, size_t controller);

struct FamilyResult {
  std::string family;
  PathSet set = PathSet::Test;
  std::uint64_t first = 0;
  std::vector<std::string> controllers;
  std::vector<PathRecord> paths;
  std::vector<LawSummary> summary;  // per controller
  // The generator: paths whose desired path enters the region / only comes near it; the draws
  // rejected before them, by reason.
  int inside = 0, near = 0, rejected = 0;
  std::map<std::string, int> rejected_by_reason;
  Quantiles min_ratio;  // over the paths: the smallest |s| / s0 of the region along the desired path
  Quantiles min_named;  // the smallest |named factor| (FamilySpec::named) along it
  double generate_seconds = 0.0, run_seconds = 0.0;  // wall
  double cpu_seconds = 0.0;                          // the process's CPU time (all threads) for both
};

// Generates and runs everything, `jobs` threads; throws ScenarioError for an unknown family,
// std::invalid_argument for an unknown controller (before anything runs).
std::vector<FamilyResult> runBenchmark(const BenchmarkRequest& req);

// The results as JSON (per family: the summary per law and a record per path) and as Markdown
// (one table per family, one row per law). `command`: the command line, quoted in both.
std::string benchmarkJson(const std::vector<FamilyResult>& results, const BenchmarkRequest& req,
                          const std::string& command, double wall_seconds);
std::string benchmarkMarkdown(const std::vector<FamilyResult>& results, const BenchmarkRequest& req,
                              const std::string& command, double wall_seconds);

}  // namespace singularis
