#include "common.hpp"

SINGULARIS_PLUGIN(registry) {
  // The application's topic types first, as an out-of-tree plugin brings its own.
  singularis::robot_msgs::addTopicTypes(registry);
  singularis::robot::registerKinematics(registry);
  singularis::robot::registerRegionDetector(registry);
  singularis::robot::registerOscController(registry);
  singularis::robot::registerTrajectory(registry);
  singularis::robot::registerOdePlant(registry);
  singularis::robot::registerMetrics(registry);
}
