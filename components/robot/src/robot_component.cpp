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

void RobotComponent::resolveRobot(std::optional<Scenario>& scenario, std::string& urdf) const {
  scenario.reset();
  try {
    // A bare name ("wrist-crossing", as singularis sim --scenario takes it) is a shipped scenario;
    // anything with a '/' or ending in .xml is a file, relative to the deployment's directory.
    const std::string& v = *scenario_;
    const bool name = v.find('/') == std::string::npos && (v.size() < 4 || v.compare(v.size() - 4, 4, ".xml") != 0);
    if (!v.empty()) scenario = loadScenario(name ? v : context().resolvePath(v));
  } catch (const std::exception& e) {
    throw framework::ParameterError("scenario", e.what());
  }
  const std::string own = context().resolvePath(*urdf_);
  if (!scenario) {
    urdf = own;
    return;
  }
  urdf = scenario->urdf;
  if (!urdf_.isSet()) return;
  std::error_code ec;
  if (!std::filesystem::equivalent(own, urdf, ec) || ec)
    throw framework::ParameterError("urdf", "'" + own + "' is not the robot of the scenario (" + scenario->file +
                                                " names " + urdf + "); name the robot once");
}

void RobotComponent::loadRobot() { resolveRobot(scenario_value_, urdf_path_); }

void RobotComponent::checkParameters() const {
  std::optional<Scenario> scenario;
  std::string urdf;
  resolveRobot(scenario, urdf);
  std::optional<Model> model;
  try {
    model.emplace(buildModelFromUrdfFile(urdf));
  } catch (const std::exception& e) {
    throw framework::ParameterError(scenario ? "scenario" : "urdf", e.what());
  }
  checkRobotParameters(scenario, *model);
}

const Scenario& RobotComponent::requireScenario() const {
  needScenario(scenario_value_);
  return *scenario_value_;
}

void RobotComponent::needScenario(const std::optional<Scenario>& scenario) const {
  if (!scenario)
    throw framework::ParameterError("scenario", "type '" + context().type +
                                                    "' needs a scenario (set it once under <deployment>)");
}

Model RobotComponent::buildRobot() const { return buildModelFromUrdfFile(urdf_path_); }

}  // namespace singularis::robot
