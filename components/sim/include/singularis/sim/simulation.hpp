// The direct-call simulation loop: a scenario, one controller and the ODE plant at the scenario's
// rate, no middleware. It gives the reference results that the DDS deployments must reproduce.
#pragma once

#include "singularis/control/controller.hpp"
#include "singularis/control/metrics.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/plant/plant.hpp"
#include "singularis/plant/safety.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace singularis {

// Everything recorded for one control cycle (the CSV row).
struct SimCycle {
  CycleSample sample;
  VectorX q_measured, qd_measured;   // what the controllers saw (sample.q, sample.qd: the truth)
  Vector6 error = Vector6::Zero();  // controller's e = [p_d − p; orientation error], W
  int removed = 0;
  double blend = 0.0;
  bool replanned = false;
  bool held = false;
};

struct SimResult {
  Metrics metrics;
  std::vector<SimCycle> cycles;
  PlantCounters plant;
  int replans = 0;
  double wall_seconds = 0.0;
  // What the plant's safety monitor (plant/safety.hpp, default limits) found, report only: the
  // simulation runs every law to its end whatever it finds (the comparison measures the failing
  // baselines; a deployment of the same run would have held the arm and stopped at safety.t).
  SafetyFinding safety;
  std::string safety_text;  // SafetyMonitor::describe(), "" if it never tripped
};

// The controller configuration for a law name (the gains every law shares, the law, and friction
// compensation matching the scenario's plant). Throws std::invalid_argument listing the valid names.
ControllerConfig controllerConfigFor(const std::string& law_name, const Scenario& sc);

// Runs the scenario for its run duration. Throws ScenarioError/ModelError/PlantError on bad input.
SimResult runSimulation(const Scenario& sc, const std::string& law_name);
// The same with a controller configuration of the caller's (from controllerConfigFor, changed).
SimResult runSimulation(const Scenario& sc, const std::string& law_name, const ControllerConfig& cfg);

// Builds the metrics input from recorded cycles (shared with the deployments and recordings).
MetricsInput metricsInputFor(const Scenario& sc, const Model& model, const std::string& law_name,
                             const std::vector<CycleSample>& samples);

void writeCsv(const SimResult& r, const std::vector<std::string>& region_names, std::ostream& out);

}  // namespace singularis
