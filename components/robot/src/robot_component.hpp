// The base of every robot component: the robot and the scenario, named once per deployment.
//
// Every robot component declares the two deployment-wide parameters `urdf` (the robot description)
// and `scenario` (robot, initial state, controlled point, moves, plant and sensor settings), so that
// a deployment names them once (<param name="scenario" value=.../> under <deployment>) and the
// validator refuses a component that sets either differently (framework::Component::
// declareDeploymentWide). At configure time loadRobot() resolves them: with a scenario the robot is
// the scenario's <robot urdf>, and a `urdf` set as well must name that same file; without one, the
// `urdf` (the PUMA 560 by default).
#pragma once

#include "common.hpp"

#include "singularis/control/scenario.hpp"
#include "singularis/framework/component.hpp"

#include <optional>
#include <string>

namespace singularis::robot {

class RobotComponent : public framework::Component {
 protected:
  RobotComponent();

  // Loads the scenario (if named) and decides the robot; throws framework::ParameterError (naming
  // `scenario` or `urdf`) when the scenario cannot be read or the `urdf` and the scenario's robot
  // disagree. Call first in onConfigure().
  void loadRobot();
  // The parameter check of every robot component (framework::Component::checkParameters): the
  // scenario read, the robot decided and its URDF built into a model (which refuses a physically
  // impossible robot), then the component's own checkRobotParameters().
  void checkParameters() const final;
  // A component's own parameter checks, given the scenario (if any) and the robot's model: what its
  // onConfigure() would refuse, written once and called from there too. Throws ParameterError.
  virtual void checkRobotParameters(const std::optional<Scenario>& scenario, const Model& model) const {
    (void)scenario;
    (void)model;
  }
  // The scenario, or an error naming the component when the deployment names none.
  const Scenario& requireScenario() const;
  // Throws that error when `scenario` is empty (for checkRobotParameters()).
  void needScenario(const std::optional<Scenario>& scenario) const;
  const std::optional<Scenario>& scenario() const { return scenario_value_; }
  // The robot's URDF (absolute path) and its model.
  const std::string& robotUrdf() const { return urdf_path_; }
  Model buildRobot() const;

  framework::Parameter<std::string> urdf_, scenario_;

 private:
  // The scenario (if named) and the robot's URDF that the parameters name.
  void resolveRobot(std::optional<Scenario>& scenario, std::string& urdf) const;

  std::optional<Scenario> scenario_value_;
  std::string urdf_path_;
};

}  // namespace singularis::robot
