// The metrics table printed by `singularis sim --compare` and `singularis deploy`, from the metrics
// JSON (components/control/metrics.hpp, metricsToJson): one row per run.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace singularis::cli {

std::string metricsMarkdownTable(const std::vector<nlohmann::ordered_json>& runs);

}  // namespace singularis::cli
