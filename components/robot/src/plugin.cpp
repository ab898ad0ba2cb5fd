#include "common.hpp"

SINGULARIS_PLUGIN(registry) {
  singularis::robot::registerKinematics(registry);
  singularis::robot::registerRegionDetector(registry);
  singularis::robot::registerOscController(registry);
  singularis::robot::registerTrajectory(registry);
  singularis::robot::registerOdePlant(registry);
  singularis::robot::registerMetrics(registry);
}
