// The law constants chosen by the tuning sweep (issue 21, item 4; docs/tuning.md): per robot and
// controller, one procedure on the benchmark's `train` paths only (tools/tune_sweep.py: a grid of
// each law's constants, scored by failures, then the p95 of the worst torque step over its floor,
// then the p95 final error). The simulation (controllerConfigFor) and the deployed controller
// (osc_controller) apply them over ControllerConfig's defaults, so both run the same law.
#pragma once

#include "singularis/control/controller.hpp"

#include <string>
#include <vector>

namespace singularis {

struct TunedConstant {
  const char* robot;       // the URDF's robot name ("puma560", "ur5e")
  const char* controller;  // a law or variant name ("paper", "paper-replan", "blend", ...)
  const char* name;        // a ControllerConfig field (setControllerConstant)
  double value;
};
const std::vector<TunedConstant>& tunedConstants();

// Sets every tuned constant of (robot, controller) in cfg; a pair without a row keeps cfg as it is.
// The ablation variants ("paper+band", ...) take the paper's.
void applyTunedConstants(const std::string& robot, const std::string& controller, ControllerConfig& cfg);

}  // namespace singularis
