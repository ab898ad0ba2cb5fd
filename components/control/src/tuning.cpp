#include "singularis/control/tuning.hpp"

#include <stdexcept>

namespace singularis {

const std::vector<TunedConstant>& tunedConstants() {
  // docs/tuning.md has the sweep each row was chosen by, and the command that reproduces it.
  // Chosen by tools/tune_sweep.py on train paths 0-11 of each of the robot's three families.
  static const std::vector<TunedConstant> rows = {
      {"puma560", "paper", "type1_gain", 1600},
      {"puma560", "paper", "type2_gain", 400},
      {"puma560", "paper", "exit_damping_time", 0.4},
      {"puma560", "paper-replan", "type1_gain", 1600},
      {"puma560", "paper-replan", "type2_gain", 400},
      {"puma560", "paper-replan", "exit_damping_time", 0.4},
      {"puma560", "blend", "type1_gain", 1600},
      {"puma560", "blend", "type2_gain", 1600},
      {"puma560", "blend", "blend_width", 0.25},
      {"puma560", "dls", "dls_epsilon", 0.04},
      {"puma560", "dls", "dls_lambda_max2", 0.04},
      {"puma560", "reduced-null", "type1_gain", 1600},
      {"puma560", "reduced-null", "type2_gain", 400},
      {"puma560", "reduced-null", "type1_exit_margin", 0.5},
      {"ur5e", "paper", "type1_gain", 6400},
      {"ur5e", "paper", "type2_gain", 400},
      {"ur5e", "paper", "exit_damping_time", 0.2},
      {"ur5e", "paper-replan", "type1_gain", 6400},
      {"ur5e", "paper-replan", "type2_gain", 400},
      {"ur5e", "paper-replan", "exit_damping_time", 0.1},
      {"ur5e", "blend", "type1_gain", 1600},
      {"ur5e", "blend", "type2_gain", 400},
      {"ur5e", "blend", "blend_width", 0.25},
      {"ur5e", "dls", "dls_epsilon", 0.04},
      {"ur5e", "dls", "dls_lambda_max2", 0.08},
      {"ur5e", "reduced-null", "type1_gain", 6400},
      {"ur5e", "reduced-null", "type2_gain", 400},
      {"ur5e", "reduced-null", "type1_exit_margin", 0.1},
  };
  return rows;
}

void applyTunedConstants(const std::string& robot, const std::string& controller, ControllerConfig& cfg) {
  // The ablation variants are the paper's law with one of blend's changes: the paper's constants.
  const std::string key = controller.rfind("paper+", 0) == 0 ? "paper" : controller;
  for (const TunedConstant& t : tunedConstants()) {
    if (robot != t.robot || key != t.controller) continue;
    std::string error;
    if (!setControllerConstant(cfg, t.name, t.value, error))
      throw std::logic_error(std::string("tuned constant of ") + t.robot + "/" + t.controller + ": " + error);
  }
}

}  // namespace singularis
