#include "singularis/control/metrics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

std::vector<double> movingAverage(const std::vector<double>& x, int window) {
  const int n = static_cast<int>(x.size()), h = window / 2;
  std::vector<double> y(x.size());
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - h), hi = std::min(n - 1, i + h);
    double s = 0.0;
    for (int k = lo; k <= hi; ++k) s += x[k];
    y[i] = s / (hi - lo + 1);
  }
  return y;
}

using Json = nlohmann::ordered_json;

Json stepJson(const TorqueStep& st) {
  Json j;
  j["value"] = st.value;
  j["t"] = st.t;
  j["joint"] = st.joint;
  j["where"] = torqueStepWhereName(st.where);
  j["region"] = st.region.empty() ? Json(nullptr) : Json(st.region);
  const bool event = st.where != TorqueStep::Where::Outside && st.where != TorqueStep::Where::Inside;
  j["cycles_after"] = event ? Json(st.cycles_after) : Json(nullptr);
  return j;
}

Json stepJson(const std::optional<TorqueStep>& st) { return st ? stepJson(*st) : Json(nullptr); }

Json optJson(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

Json torqueStepsJson(const TorqueSteps& ts) {
  Json j;
  j["worst"] = stepJson(ts.worst);
  j["floor"] = optJson(ts.floor);
  j["quiet_steps"] = ts.quiet_steps;
  j["floor_inside"] = optJson(ts.floor_inside);
  j["floor_outside"] = optJson(ts.floor_outside);
  j["worst_over_floor"] = optJson(ts.worst_over_floor);
  j["clean"] = ts.clean ? Json(*ts.clean) : Json(nullptr);
  j["clean_multiple"] = kCleanStepMultiple;
  Json pj = Json::array();
  for (const TorqueStep& st : ts.per_joint) pj.push_back(stepJson(st));
  j["per_joint"] = pj;
  Json regions = Json::object();
  for (const auto& [name, pr] : ts.regions) {
    Json r;
    r["inside"] = stepJson(pr.inside);
    r["entry"] = stepJson(pr.entry);
    r["exit"] = stepJson(pr.exit);
    regions[name] = r;
  }
  j["regions"] = regions;
  j["event"] = stepJson(ts.event);
  return j;
}

}  // namespace

Metrics computeMetrics(const MetricsInput& in) {
  Metrics m;
  m.scenario = in.scenario;
  m.controller = in.controller;
  m.nominal_duration_s = in.nominal_duration_s;
  const auto& s = in.samples;
  const size_t N = s.size();
  for (const auto& name : in.region_names) m.boundary_crossings[name] = 0;
  if (N == 0) return m;
  const double dt = N > 1 ? (s.back().t - s.front().t) / static_cast<double>(N - 1) : 0.0;

  // Time to goal: scan back for the last cycle that fails the goal test.
  long last_fail = -1;
  for (long k = static_cast<long>(N) - 1; k >= 0; --k) {
    const bool ok = (s[k].p - in.goal_position).norm() < kGoalPositionTolerance &&
                    angleBetween(s[k].R, in.goal_orientation) * kRadToDeg < kGoalOrientationToleranceDeg &&
                    s[k].v.norm() < kGoalSpeedTolerance;
    if (!ok) {
      last_fail = k;
      break;
    }
  }
  if (last_fail < static_cast<long>(N) - 1) m.time_to_goal_s = s[last_fail + 1].t - s.front().t;
  m.final_position_error_mm = (s.back().p - in.goal_position).norm() * 1e3;

  double sum_sq = 0.0, sum_sq_inside = 0.0;
  int inside_count = 0;
  const int R = static_cast<int>(in.region_names.size());
  for (size_t k = 0; k < N; ++k) {
    const double e = (s[k].p - s[k].p_d).norm();
    m.max_position_error_mm = std::max(m.max_position_error_mm, e * 1e3);
    sum_sq += e * e;
    m.max_orientation_error_deg = std::max(m.max_orientation_error_deg, angleBetween(s[k].R, s[k].R_d) * kRadToDeg);
    bool any = false;
    for (int r = 0; r < R; ++r) {
      any = any || s[k].inside[r];
      if (k > 0 && s[k].inside[r] != s[k - 1].inside[r]) {
        ++m.boundary_crossings[in.region_names[r]];
      }
    }
    if (any) {
      sum_sq_inside += e * e;
      ++inside_count;
    }
    for (Eigen::Index j = 0; j < s[k].tau.size(); ++j) {
      const double lim = j < in.effort_limits.size() ? in.effort_limits[j] : 0.0;
      if (lim > 0.0) m.peak_torque_ratio = std::max(m.peak_torque_ratio, std::abs(s[k].tau[j]) / lim);
    }
    bool saturated = false;
    for (Eigen::Index j = 0; j < s[k].tau.size() && j < in.effort_limits.size(); ++j)
      saturated = saturated || (in.effort_limits[j] > 0.0 && std::abs(s[k].tau[j]) > in.effort_limits[j]);
    m.saturated_cycles += saturated ? 1 : 0;
    if (s[k].qd.size() > 0) m.peak_joint_speed = std::max(m.peak_joint_speed, s[k].qd.cwiseAbs().maxCoeff());
  }
  m.rms_position_error_mm = std::sqrt(sum_sq / static_cast<double>(N)) * 1e3;
  if (inside_count > 0) m.rms_error_inside_mm = std::sqrt(sum_sq_inside / inside_count) * 1e3;
  m.time_inside_s = inside_count * dt;

  m.torque_steps = computeTorqueSteps(in);
  m.max_torque_jump = m.torque_steps.worst.value;
  for (const auto& [name, pr] : m.torque_steps.regions)
    if (pr.exit) m.max_torque_jump_at_exit = std::max(m.max_torque_jump_at_exit.value_or(0.0), pr.exit->value);
  m.torque_jump_noise_floor = m.torque_steps.floor;

  // Jerk: light zero-phase filtering of each coordinate, then third differences.
  if (N > 3 && dt > 0.0) {
    std::array<std::vector<double>, 3> x;
    for (int c = 0; c < 3; ++c) {
      x[c].resize(N);
      for (size_t k = 0; k < N; ++k) x[c][k] = s[k].p[c];
      x[c] = movingAverage(movingAverage(x[c], kJerkFilterWindow), kJerkFilterWindow);
    }
    // Only where both passes of the filter saw a full window: the shrinking window at the ends
    // would bend the signal and dominate a third difference.
    const size_t h = kJerkFilterWindow / 2, first = 4 * h + 3, last = N > 2 * h ? N - 2 * h : 0;
    double integral = 0.0;
    for (size_t k = first; k < last; ++k) {
      double sq = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double j = (x[c][k] - 3 * x[c][k - 1] + 3 * x[c][k - 2] - x[c][k - 3]) / (dt * dt * dt);
        sq += j * j;
      }
      integral += sq * dt;
    }
    m.jerk_integral = integral;
  }
  return m;
}

std::string torqueStepToJson(const TorqueStep& st) { return stepJson(st).dump(); }

std::string metricsToJson(const Metrics& m, int indent) {
  const auto opt = optJson;
  Json j;
  j["scenario"] = m.scenario;
  j["controller"] = m.controller;
  j["nominal_duration_s"] = m.nominal_duration_s;
  j["time_to_goal_s"] = opt(m.time_to_goal_s);
  j["final_position_error_mm"] = m.final_position_error_mm;
  j["max_position_error_mm"] = m.max_position_error_mm;
  j["rms_position_error_mm"] = m.rms_position_error_mm;
  j["max_orientation_error_deg"] = m.max_orientation_error_deg;
  j["rms_error_inside_mm"] = opt(m.rms_error_inside_mm);
  j["max_torque_jump"] = m.max_torque_jump;
  j["max_torque_jump_at_exit"] = opt(m.max_torque_jump_at_exit);
  j["torque_jump_noise_floor"] = opt(m.torque_jump_noise_floor);
  j["torque_steps"] = torqueStepsJson(m.torque_steps);
  Json bc = Json::object();
  for (const auto& [k, v] : m.boundary_crossings) bc[k] = v;
  j["boundary_crossings"] = bc;
  j["time_inside_s"] = m.time_inside_s;
  j["jerk_integral"] = m.jerk_integral;
  j["peak_torque_ratio"] = m.peak_torque_ratio;
  j["saturated_cycles"] = m.saturated_cycles;
  j["peak_joint_speed"] = m.peak_joint_speed;
  return j.dump(indent);
}

}  // namespace singularis
