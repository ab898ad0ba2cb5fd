#include "report.hpp"

#include <iomanip>
#include <sstream>

namespace singularis::cli {
namespace {

// `precision` significant digits; null (a quantity that does not apply) as "–".
std::string fmt(const nlohmann::ordered_json& v, int precision) {
  if (v.is_null()) return "–";
  std::ostringstream s;
  s << std::setprecision(precision) << v.get<double>();
  return s.str();
}

std::string crossings(const nlohmann::ordered_json& bc) {
  std::string s;
  for (const auto& [k, v] : bc.items())
    if (v.get<int>() > 0) s += (s.empty() ? "" : " ") + k + ":" + std::to_string(v.get<int>());
  return s.empty() ? "0" : s;
}

}  // namespace

std::string torqueStepPlace(const nlohmann::ordered_json& step) {
  if (step.is_null()) return "–";
  std::ostringstream o;
  o << step.at("where").get<std::string>();
  if (!step.at("region").is_null()) o << ' ' << step.at("region").get<std::string>();
  if (!step.at("cycles_after").is_null()) o << " +" << step.at("cycles_after").get<int>();
  o << ", j" << step.at("joint").get<int>() << ", " << std::fixed << std::setprecision(3) << step.at("t").get<double>()
    << " s";
  return o.str();
}

std::string metricsMarkdownTable(const std::vector<nlohmann::ordered_json>& runs) {
  std::ostringstream o;
  o << "| scenario | controller | time to goal s | final mm | max err mm | rms err mm | max ori deg | rms inside mm "
       "| max Δτ N·m | worst Δτ at | max Δτ exit N·m | noise floor N·m | Δτ/floor | crossings | inside s | jerk | peak τ/lim | sat cycles "
       "| peak q̇ rad/s |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : runs) {
    const nlohmann::ordered_json steps = m.value("torque_steps", nlohmann::ordered_json::object());
    o << "| " << m.at("scenario").get<std::string>() << " | " << m.at("controller").get<std::string>() << " | "
      << fmt(m.at("time_to_goal_s"), 4) << " | " << fmt(m.at("final_position_error_mm"), 3) << " | "
      << fmt(m.at("max_position_error_mm"), 3) << " | " << fmt(m.at("rms_position_error_mm"), 3) << " | "
      << fmt(m.at("max_orientation_error_deg"), 3) << " | " << fmt(m.at("rms_error_inside_mm"), 3) << " | "
      << fmt(m.at("max_torque_jump"), 3) << " | " << torqueStepPlace(steps.value("worst", nlohmann::ordered_json()))
      << " | " << fmt(m.at("max_torque_jump_at_exit"), 3) << " | "
      << fmt(m.value("torque_jump_noise_floor", nlohmann::ordered_json()), 3) << " | "
      << fmt(steps.value("worst_over_floor", nlohmann::ordered_json()), 3) << " | "
      << crossings(m.at("boundary_crossings")) << " | " << fmt(m.at("time_inside_s"), 3) << " | "
      << fmt(m.at("jerk_integral"), 3) << " | " << fmt(m.at("peak_torque_ratio"), 3) << " | "
      << m.at("saturated_cycles").get<long long>() << " | " << fmt(m.at("peak_joint_speed"), 3) << " |\n";
  }
  return o.str();
}

}  // namespace singularis::cli
