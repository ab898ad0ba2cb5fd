#include "robot_component.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace singularis::robot {

RobotComponent::RobotComponent() {
  declareParameter(urdf_, "urdf", std::string(defaultUrdf()),
                   "robot description (URDF file); with a scenario, it must be the scenario's robot (deployment-wide)");
  declareParameter(scenario_, "scenario", std::string(),
                   "scenario (name or path): robot, start state, controlled point, moves, plant and sensors "
                   "(deployment-wide; empty: none)");
  declareDeploymentWide(urdf_);
  declareDeploymentWide(scenario_);
}

void RobotComponent::loadRobot() {
  scenario_value_.reset();
  if (!scenario_->empty()) scenario_value_ = loadScenario(context().resolvePath(*scenario_));
  const std::string own = context().resolvePath(*urdf_);
  if (!scenario_value_) {
    urdf_path_ = own;
    return;
  }
  urdf_path_ = scenario_value_->urdf;
  if (!urdf_.isSet()) return;
  std::error_code ec;
  if (!std::filesystem::equivalent(own, urdf_path_, ec) || ec)
    throw std::invalid_argument("parameter 'urdf' (" + own + ") is not the robot of the scenario (" +
                                scenario_value_->file + " names " + urdf_path_ + "); name the robot once");
}

const Scenario& RobotComponent::requireScenario() const {
  if (!scenario_value_)
    throw std::invalid_argument("parameter 'scenario': type '" + context().type +
                                "' needs a scenario (set it once under <deployment>)");
  return *scenario_value_;
}

Model RobotComponent::buildRobot() const { return buildModelFromUrdfFile(urdf_path_); }

}  // namespace singularis::robot
