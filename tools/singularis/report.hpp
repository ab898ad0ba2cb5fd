// The metrics table printed by `singularis sim --compare` and `singularis deploy`, from the metrics
// JSON (components/control/metrics.hpp, metricsToJson): one row per run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace singularis::cli {

std::string metricsMarkdownTable(const std::vector<nlohmann::ordered_json>& runs);

// Where a torque step of the metrics JSON (torque_steps.worst, ...) was: "exit wrist +4, j4, 3.410 s",
// "inside wrist, j1, 2.941 s", "outside, j2, 0.001 s"; "–" for null.
std::string torqueStepPlace(const nlohmann::ordered_json& step);

}  // namespace singularis::cli
