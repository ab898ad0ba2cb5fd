// What the robot components share: the registration functions and small parameter helpers.
#pragma once

#include "singularis/framework/registry.hpp"
#include "singularis/model/model.hpp"
#include "singularis/robot_msgs/topic_types.hpp"

#include <sstream>
#include <stdexcept>
#include <string>

namespace singularis::robot {

void registerKinematics(framework::ComponentRegistry& registry);
void registerRegionDetector(framework::ComponentRegistry& registry);
void registerOscController(framework::ComponentRegistry& registry);
void registerTrajectory(framework::ComponentRegistry& registry);
void registerOdePlant(framework::ComponentRegistry& registry);
void registerMetrics(framework::ComponentRegistry& registry);

// The robot description shipped with the project (found at run time: dataDirectory()).
inline std::string defaultUrdf() { return defaultUrdfPath(); }

// "x y z" (m) -> vector; throws std::invalid_argument naming the parameter.
inline Vector3d parseVector3(const std::string& text, const char* parameter) {
  std::istringstream in(text);
  Vector3d v;
  if (!(in >> v.x() >> v.y() >> v.z())) {
    throw std::invalid_argument(std::string("parameter '") + parameter + "': expected three numbers \"x y z\", got '" +
                                text + "'");
  }
  std::string rest;
  if (in >> rest) throw std::invalid_argument(std::string("parameter '") + parameter + "': trailing text '" + rest + "'");
  return v;
}

// The model of a URDF parameter (relative paths against the deployment's directory).
inline Model loadModel(const framework::ComponentContext& context, const std::string& urdf) {
  return buildModelFromUrdfFile(context.resolvePath(urdf));
}

}  // namespace singularis::robot
