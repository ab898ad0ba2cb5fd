#include "singularis/sim/benchmark.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

namespace singularis {
namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Runs task(i) for i in [0, n) on `jobs` threads; the first exception is rethrown after all stop.
void parallelFor(size_t n, int jobs, const std::function<void(size_t)>& task) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= n || failed.load()) return;
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(n)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

Json opt(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json stepJson(const TorqueStep& st) { return Json::parse(torqueStepToJson(st)); }

Json quantilesJson(const Quantiles& q) {
  Json j;
  j["n"] = q.n;
  j["p50"] = q.p50;
  j["p95"] = q.p95;
  j["max"] = q.max;
  return j;
}

std::string hex(std::uint64_t x) {
  std::ostringstream o;
  o << "0x" << std::hex << std::setw(16) << std::setfill('0') << x;
  return o.str();
}

Json runJson(const RunOutcome& r) {
  const Metrics& m = r.metrics;
  const TorqueSteps& ts = m.torque_steps;
  Json j;
  j["failed"] = r.failed();
  Json reasons = Json::array();
  if (r.saturated) reasons.push_back("saturated");
  if (r.final) reasons.push_back("final");
  if (r.stall) reasons.push_back("stall");
  if (r.non_finite) reasons.push_back("non_finite");
  j["reasons"] = reasons;
  j["final_position_error_mm"] = m.final_position_error_mm;
  j["max_position_error_mm"] = m.max_position_error_mm;
  j["saturated_cycles"] = m.saturated_cycles;
  j["time_to_goal_s"] = opt(m.time_to_goal_s);
  j["held_cycles"] = r.held_cycles;
  j["cycles"] = r.cycles;
  j["planned_cycles"] = r.planned_cycles;
  j["entered"] = r.entered;
  j["time_inside_s"] = m.time_inside_s;
  j["worst_step"] = stepJson(ts.worst);
  j["floor"] = opt(ts.floor);
  j["floor_inside"] = opt(ts.floor_inside);
  j["floor_outside"] = opt(ts.floor_outside);
  j["worst_over_floor"] = opt(ts.worst_over_floor);
  j["clean"] = ts.clean ? Json(*ts.clean) : Json(nullptr);
  j["max_torque_jump_at_exit"] = opt(m.max_torque_jump_at_exit);
  return j;
}

Json pathJson(const PathRecord& p, const std::vector<std::string>& controllers) {
  const FamilyPath& f = p.path;
  Json j;
  j["index"] = f.index;
  j["seed"] = hex(f.draw.seed);
  j["attempts"] = f.attempts;
  j["rejected"] = f.rejected;
  Json d;
  d["dq0_rad"] = std::vector<double>(f.draw.dq0.data(), f.draw.dq0.data() + f.draw.dq0.size());
  d["goal_offset_mm"] = {f.draw.goal_offset.x() * 1e3, f.draw.goal_offset.y() * 1e3, f.draw.goal_offset.z() * 1e3};
  d["duration_s"] = f.draw.duration;
  d["payload_kg"] = f.draw.payload_mass;
  d["noise_counts"] = f.draw.noise_counts;
  d["noise_seed"] = f.draw.noise_seed;
  j["draw"] = d;
  Json c;
  c["min_ratio"] = f.check.min_ratio;
  c["t_min_s"] = f.check.t_min;
  c["inside"] = f.check.inside;
  c["start_inside"] = f.check.start_inside;
  c["min_named_factor"] = f.check.measure.min_named;
  c["ik_residual_m"] = f.check.measure.max_position_residual;
  c["min_limit_margin_rad"] = f.check.measure.min_limit_margin;
  c["limit_joint"] = f.check.measure.limit_joint;
  j["check"] = c;
  Json runs = Json::object();
  for (size_t i = 0; i < controllers.size() && i < p.runs.size(); ++i) runs[controllers[i]] = runJson(p.runs[i]);
  j["runs"] = runs;
  return j;
}

Json summaryJson(const LawSummary& s) {
  Json j;
  j["paths"] = s.paths;
  j["failures"] = s.failures;
  j["failure_rate"] = s.failure_rate;
  j["failed_by"] = {{"saturated", s.saturated}, {"final", s.final}, {"stall", s.stall}, {"non_finite", s.non_finite}};
  j["clean"] = s.clean;
  j["entered"] = s.entered;
  j["final_position_error_mm"] = quantilesJson(s.final_error_mm);
  j["max_position_error_mm"] = quantilesJson(s.max_error_mm);
  j["saturated_cycles"] = quantilesJson(s.saturated_cycles);
  j["worst_step"] = quantilesJson(s.worst_step);
  j["floor"] = quantilesJson(s.floor);
  j["worst_over_floor"] = quantilesJson(s.worst_over_floor);
  j["time_to_goal_s"] = quantilesJson(s.time_to_goal_s);
  Json w = Json::object();
  for (const auto& [k, v] : s.worst_where) w[k] = v;
  j["worst_where"] = w;
  j["worst"] = {{"path", s.worst_path}, {"step", stepJson(s.worst_path_step)}};
  return j;
}

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream o;
  o << std::setprecision(digits) << v;
  return o.str();
}

std::string triple(const Quantiles& q, int digits = 3) {
  if (q.n == 0) return "–";
  return fmt(q.p50, digits) + " / " + fmt(q.p95, digits) + " / " + fmt(q.max, digits);
}

std::string place(const TorqueStep& st) {
  std::ostringstream o;
  o << torqueStepWhereName(st.where);
  if (!st.region.empty()) o << ' ' << st.region;
  if (st.where != TorqueStep::Where::Outside && st.where != TorqueStep::Where::Inside) o << " +" << st.cycles_after;
  o << ", j" << st.joint << ", " << std::fixed << std::setprecision(3) << st.t << " s";
  return o.str();
}

}  // namespace

Quantiles quantiles(std::vector<double> v) {
  Quantiles q;
  q.n = static_cast<int>(v.size());
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  auto rank = [&](double p) {
    const auto r = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, r == 0 ? 0 : r - 1)];
  };
  q.p50 = rank(0.50);
  q.p95 = rank(0.95);
  q.max = v.back();
  return q;
}

RunOutcome evaluateRun(const SimResult& r, const Scenario& sc, const std::string& region, bool start_inside) {
  RunOutcome o;
  o.metrics = r.metrics;
  const Metrics& m = o.metrics;
  o.cycles = static_cast<long>(r.cycles.size());
  o.planned_cycles = std::lround(sc.runDuration() / sc.dt);
  for (const SimCycle& c : r.cycles) o.held_cycles += c.held ? 1 : 0;
  const auto it = m.boundary_crossings.find(region);
  o.entered = start_inside || (it != m.boundary_crossings.end() && it->second > 0);
  o.saturated = m.saturated_cycles > 0;
  o.final = !(m.final_position_error_mm < 1.0);
  o.stall = !m.time_to_goal_s.has_value();
  o.non_finite = o.held_cycles > 0 || o.cycles < o.planned_cycles || !std::isfinite(m.final_position_error_mm) ||
                 !std::isfinite(m.max_position_error_mm) || !std::isfinite(m.max_torque_jump);
  o.wall_seconds = r.wall_seconds;
  return o;
}

LawSummary summarizeLaw(const std::string& law, const std::vector<PathRecord>& paths, size_t controller) {
  LawSummary s;
  s.law = law;
  std::vector<double> fin, mx, sat, worst, floor, ratio, ttg;
  for (const PathRecord& p : paths) {
    if (controller >= p.runs.size()) continue;
    const RunOutcome& r = p.runs[controller];
    const Metrics& m = r.metrics;
    ++s.paths;
    s.failures += r.failed() ? 1 : 0;
    s.saturated += r.saturated ? 1 : 0;
    s.final += r.final ? 1 : 0;
    s.stall += r.stall ? 1 : 0;
    s.non_finite += r.non_finite ? 1 : 0;
    s.clean += m.torque_steps.clean.value_or(false) ? 1 : 0;
    s.entered += r.entered ? 1 : 0;
    fin.push_back(m.final_position_error_mm);
    mx.push_back(m.max_position_error_mm);
    sat.push_back(m.saturated_cycles);
    worst.push_back(m.torque_steps.worst.value);
    if (m.torque_steps.floor) floor.push_back(*m.torque_steps.floor);
    if (m.torque_steps.worst_over_floor) ratio.push_back(*m.torque_steps.worst_over_floor);
    if (m.time_to_goal_s) ttg.push_back(*m.time_to_goal_s);
    ++s.worst_where[torqueStepWhereName(m.torque_steps.worst.where)];
    if (s.paths == 1 || m.torque_steps.worst.value > s.worst_path_step.value) {
      s.worst_path_step = m.torque_steps.worst;
      s.worst_path = p.path.index;
    }
  }
  s.failure_rate = s.paths > 0 ? static_cast<double>(s.failures) / s.paths : 0.0;
  s.final_error_mm = quantiles(fin);
  s.max_error_mm = quantiles(mx);
  s.saturated_cycles = quantiles(sat);
  s.worst_step = quantiles(worst);
  s.floor = quantiles(floor);
  s.worst_over_floor = quantiles(ratio);
  s.time_to_goal_s = quantiles(ttg);
  return s;
}

std::vector<FamilyResult> runBenchmark(const BenchmarkRequest& req) {
  std::vector<const FamilySpec*> specs;
  for (const std::string& name : req.families) specs.push_back(&familyByName(name));
  if (req.paths < 1) throw std::invalid_argument("the benchmark needs at least one path");
  if (req.controllers.empty()) throw std::invalid_argument("the benchmark needs at least one controller");
  {
    const Scenario probe = loadScenario(specs.front()->base);
    for (const std::string& c : req.controllers) controllerConfigFor(c, probe);  // unknown names throw here
  }
  std::vector<FamilyResult> results;
  for (const FamilySpec* f : specs) {
    const std::clock_t cpu0 = std::clock();
    FamilyResult fr;
    fr.family = f->name;
    fr.set = req.set;
    fr.first = req.first;
    fr.controllers = req.controllers;
    fr.paths.resize(static_cast<size_t>(req.paths));
    const auto t_gen = Clock::now();
    parallelFor(fr.paths.size(), req.jobs, [&](size_t i) {
      PathRecord& p = fr.paths[i];
      p.path = generatePath(*f, req.set, req.first + i);
      if (req.conditions) req.conditions(p.path.scenario);
      p.runs.resize(req.controllers.size());
    });
    fr.generate_seconds = seconds(t_gen);
    const auto t_run = Clock::now();
    const size_t L = req.controllers.size();
    parallelFor(fr.paths.size() * L, req.jobs, [&](size_t i) {
      PathRecord& p = fr.paths[i / L];
      const std::string& law = req.controllers[i % L];
      const Scenario& sc = p.path.scenario;
      const ControllerConfig cfg = req.config ? req.config(law, sc) : controllerConfigFor(law, sc);
      const SimResult r = runSimulation(sc, law, cfg);
      p.runs[i % L] = evaluateRun(r, sc, f->region, p.path.check.start_inside);
    });
    fr.run_seconds = seconds(t_run);
    fr.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    std::vector<double> ratios, named;
    for (const PathRecord& p : fr.paths) {
      (p.path.check.inside ? fr.inside : fr.near) += 1;
      fr.rejected += static_cast<int>(p.path.rejected.size());
      for (const std::string& why : p.path.rejected) ++fr.rejected_by_reason[why];
      ratios.push_back(p.path.check.min_ratio);
      named.push_back(p.path.check.measure.min_named);
    }
    fr.min_ratio = quantiles(ratios);
    fr.min_named = quantiles(named);
    for (size_t c = 0; c < L; ++c) fr.summary.push_back(summarizeLaw(req.controllers[c], fr.paths, c));
    results.push_back(std::move(fr));
  }
  return results;
}

std::string benchmarkJson(const std::vector<FamilyResult>& results, const BenchmarkRequest& req,
                          const std::string& command, double wall_seconds) {
  Json j;
  j["command"] = command;
  j["set"] = pathSetName(req.set);
  j["first"] = req.first;
  j["paths"] = req.paths;
  j["controllers"] = req.controllers;
  j["jobs"] = req.jobs;
  j["wall_seconds"] = wall_seconds;
  j["definitions"] = {
      {"failure", "saturated (saturated_cycles > 0) or final (final_position_error_mm >= 1) or stall "
                  "(time_to_goal_s null) or non_finite (held_cycles > 0, cycles < planned_cycles or a non-finite metric)"},
      {"clean", "worst_step.value <= clean_multiple x floor (the run's noise floor, metrics torque_steps.floor)"},
      {"clean_multiple", kCleanStepMultiple},
      {"percentiles", "nearest rank: p(q) of n values is the ceil(q n)-th smallest"},
      {"seed", "splitmix64(set_tag << 56 | family_id << 48 | index), set_tag train 1, test 2"}};
  Json fams = Json::array();
  for (const FamilyResult& fr : results) {
    const FamilySpec& f = familyByName(fr.family);
    Json fj;
    fj["family"] = fr.family;
    fj["base"] = f.base;
    fj["region"] = f.region;
    fj["singularity"] = f.singularity;
    fj["set"] = pathSetName(fr.set);
    fj["first"] = fr.first;
    fj["paths"] = fr.paths.size();
    Json gen;
    gen["inside"] = fr.inside;
    gen["near"] = fr.near;
    gen["rejected"] = fr.rejected;
    Json why = Json::object();
    for (const auto& [k, v] : fr.rejected_by_reason) why[k] = v;
    gen["rejected_by_reason"] = why;
    gen["min_ratio"] = quantilesJson(fr.min_ratio);
    gen["min_named_factor"] = quantilesJson(fr.min_named);
    fj["generator"] = gen;
    fj["generate_seconds"] = fr.generate_seconds;
    fj["run_seconds"] = fr.run_seconds;
    fj["cpu_seconds"] = fr.cpu_seconds;
    Json sum = Json::object();
    for (const LawSummary& s : fr.summary) sum[s.law] = summaryJson(s);
    fj["summary"] = sum;
    fj["path_records"] = Json::array();
    fams.push_back(fj);
  }
  j["families"] = fams;
  // Indented, but each path record on one line (200 paths x 6 laws stay a few hundred kB).
  std::string text = j.dump(1);
  const std::string empty = "\"path_records\": []";
  size_t at = 0;
  for (const FamilyResult& fr : results) {
    at = text.find(empty, at);
    std::string recs = "\"path_records\": [";
    for (size_t i = 0; i < fr.paths.size(); ++i)
      recs += (i ? ",\n  " : "\n  ") + pathJson(fr.paths[i], fr.controllers).dump();
    recs += "\n  ]";
    text.replace(at, empty.size(), recs);
    at += recs.size();
  }
  return text;
}

std::string benchmarkMarkdown(const std::vector<FamilyResult>& results, const BenchmarkRequest& req,
                              const std::string& command, double wall_seconds) {
  std::ostringstream o;
  o << "`" << command << "` (" << fmt(wall_seconds) << " s wall, " << req.jobs << " jobs)\n\n";
  o << "Failure: a saturated cycle, a final error of 1 mm or more, no time to goal (stall) or a non-finite "
       "torque; clean: the largest torque step within "
    << fmt(kCleanStepMultiple) << "x the run's noise floor. Distributions as p50 / p95 / worst (nearest rank).\n";
  for (const FamilyResult& fr : results) {
    const FamilySpec& f = familyByName(fr.family);
    o << "\n### " << fr.family << " (" << pathSetName(fr.set) << " paths " << fr.first << "–"
      << fr.first + fr.paths.size() - 1 << ", around " << f.base << ")\n\n";
    o << fr.paths.size() << " paths; their desired path enters the " << f.region << " region on " << fr.inside
      << " and comes within " << fmt(kNearRatio) << " s0 of it on " << fr.near << " (min |s|/s0 along it "
      << triple(fr.min_ratio) << "; the " << f.singularity << " factor's min |·| " << triple(fr.min_named) << "); "
      << fr.rejected << " draws rejected";
    if (!fr.rejected_by_reason.empty()) {
      o << " (";
      bool first = true;
      for (const auto& [k, v] : fr.rejected_by_reason) {
        o << (first ? "" : ", ") << k << ": " << v;
        first = false;
      }
      o << ")";
    }
    o << ". Generated in " << fmt(fr.generate_seconds) << " s, run in " << fmt(fr.run_seconds) << " s wall ("
      << fmt(fr.cpu_seconds) << " s CPU).\n\n";
    o << "| law | failure rate | sat / final / stall / non-finite | final err mm | max err mm | sat cycles | worst Δτ N·m "
         "| floor N·m | Δτ/floor | clean | entered | time to goal s | worst Δτ at (paths) | worst path |\n";
    o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const LawSummary& s : fr.summary) {
      std::string where;
      for (const auto& [k, v] : s.worst_where) where += (where.empty() ? "" : ", ") + k + " " + std::to_string(v);
      o << "| " << s.law << " | " << fmt(100.0 * s.failure_rate) << " % (" << s.failures << "/" << s.paths << ") | "
        << s.saturated << " / " << s.final << " / " << s.stall << " / " << s.non_finite << " | "
        << triple(s.final_error_mm) << " | " << triple(s.max_error_mm) << " | " << triple(s.saturated_cycles) << " | "
        << triple(s.worst_step) << " | " << triple(s.floor) << " | " << triple(s.worst_over_floor) << " | " << s.clean
        << "/" << s.paths << " | " << s.entered << "/" << s.paths << " | " << triple(s.time_to_goal_s) << " (" << s.time_to_goal_s.n << ") | " << where << " | "
        << s.worst_path << ": " << fmt(s.worst_path_step.value) << " N·m, " << place(s.worst_path_step) << " |\n";
    }
  }
  return o.str();
}

}  // namespace singularis
