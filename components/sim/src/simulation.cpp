#include "singularis/sim/simulation.hpp"

#include "singularis/control/generator.hpp"
#include "singularis/control/joint_observer.hpp"
#include "singularis/control/regions.hpp"
#include "singularis/model/sensors.hpp"

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <iomanip>
#include <stdexcept>

namespace singularis {

ControllerConfig controllerConfigFor(const std::string& law_name, const Scenario& sc) {
  ControllerConfig cfg;
  if (!parseController(law_name, cfg)) {
    std::string list;
    for (const auto& n : controlLawNames()) list += (list.empty() ? "" : ", ") + n;
    for (const auto& n : ablationNames()) list += ", " + n;
    throw std::invalid_argument("unknown controller '" + law_name + "' (valid: " + list + ")");
  }
  cfg.friction_compensation = sc.friction;
  return cfg;
}

MetricsInput metricsInputFor(const Scenario& sc, const Model& model, const std::string& law_name,
                             const std::vector<CycleSample>& samples) {
  MetricsInput in;
  in.scenario = sc.name;
  in.controller = law_name;
  in.nominal_duration_s = sc.nominalDuration();
  in.goal_position = sc.moves.back().position;
  in.goal_orientation = sc.moves.back().orientation;
  in.effort_limits = model.effortLimits();
  const auto detector = makeSingularityModel(model, sc.regions);
  ModelState ms(model.dof());
  RegionState rs;
  detector->update(ms, rs);
  for (int i = 0; i < rs.count; ++i) in.region_names.emplace_back(rs.regions[i].name);
  in.samples = samples;
  return in;
}

SimResult runSimulation(const Scenario& sc, const std::string& law_name) {
  return runSimulation(sc, law_name, controllerConfigFor(law_name, sc));
}

SimResult runSimulation(const Scenario& sc, const std::string& law_name, const ControllerConfig& cfg) {
  const Model model = buildModelFromUrdfFile(sc.urdf);
  PlantConfig pcfg;
  pcfg.dt = sc.dt;
  pcfg.friction = sc.friction;
  pcfg.limits = sc.limits;
  Model plant_model = model;  // the plant carries the unmodelled payload, the controllers do not
  if (sc.payload_mass > 0.0) addPointMass(plant_model, plant_model.frameIndex(sc.frame), sc.payload_mass, sc.payload_com);
  Plant plant(plant_model, pcfg);
  plant.reset(sc.q0, sc.qd0);
  SafetyMonitor monitor(SafetyConfig{}, plant_model.effortLimits(), sc.dt);  // report only (SimResult::safety)

  Data data(model);
  const int frame = model.frameIndex(sc.frame);
  auto detector = makeSingularityModel(model, sc.regions);
  // The arm's joint observer, as the kinematics component runs it: on the measured angles and the
  // torque the plant applied over the last step.
  JointObserver observer(model, frictionFor(cfg));
  OperationalSpaceController controller(model, cfg);
  TrajectoryGenerator generator(replanConfigFor(cfg));
  ModelState ms(model.dof());
  RegionState rs;
  TaskReference ref;
  GeneratorStatus gs;
  ControllerStatus cs;
  VectorX tau(model.dof());
  Data truth(model);  // the metrics describe the true motion, not the measured one
  JointSensors sensors(model, sc.sensors, sc.dt);  // what the controllers see
  sensors.reset(plant.output().q, plant.output().qd);

  // The moves are planned from the scenario's start pose (as the trajectory component plans them).
  computeModelState(model, data, sc.q0, sc.qd0, frame, sc.offset, ms);
  generator.start(0.0, ms.X_WE, sc.moves);

  const long cycles = std::lround(sc.runDuration() / sc.dt);
  SimResult result;
  result.cycles.reserve(static_cast<size_t>(cycles));
  const auto t_start = std::chrono::steady_clock::now();
  for (long k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(k) * sc.dt;
    const PlantOutput& out = plant.output();
    if (k > 0) sensors.measure(out.q, out.qd);
    computeModelState(model, data, sensors.q(), sensors.qd(), frame, sc.offset, ms);
    observer.update(t, out.tau_applied, ms);
    detector->update(ms, rs);
    generator.update(t, ms, rs, ref, gs);
    controller.update(t, ms, rs, ref, tau, cs);

    SimCycle c;
    c.q_measured = sensors.q();
    c.qd_measured = sensors.qd();
    CycleSample& s = c.sample;
    s.t = t;
    s.q = out.q;
    s.qd = out.qd;
    s.tau = tau;
    const Pose X_WF_true = framePose(model, truth, out.q, frame);
    s.p = X_WF_true * sc.offset;
    s.p_d = ref.p;
    s.R = Eigen::Quaterniond(X_WF_true.R);
    s.R_d = ref.R;
    {
      Matrix6X Jt;
      pointJacobian(model, truth, out.q, frame, sc.offset, Jt);
      s.v = (Jt * out.qd).head<3>();
    }
    for (int i = 0; i < rs.count && i < kMaxRecordedRegions; ++i) {
      s.factor[i] = rs.regions[i].factor;
      s.inside[i] = rs.regions[i].active;
    }
    c.error = cs.error;
    c.removed = cs.removed_directions;
    c.blend = cs.blend;
    c.replanned = gs.replanned;
    s.replanned = gs.replanned;
    c.held = cs.held;
    result.cycles.push_back(c);

    plant.step(tau);
    // (The error after the step, as the deployed plant judges it: the true position of the
    // controlled point against this cycle's reference.)
    monitor.observe(tau, plant.output().t,
                    (framePose(model, truth, plant.output().q, frame) * sc.offset - ref.p).norm());
    if (plant.output().code == StepCode::kFault) break;
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.plant = plant.counters();
  result.replans = gs.replans;
  result.safety = monitor.finding();
  result.safety_text = monitor.describe();
  std::vector<CycleSample> samples;
  samples.reserve(result.cycles.size());
  for (const auto& c : result.cycles) samples.push_back(c.sample);
  result.metrics = computeMetrics(metricsInputFor(sc, model, law_name, samples));
  return result;
}

void writeCsv(const SimResult& r, const std::vector<std::string>& region_names, std::ostream& out) {
  const int n = r.cycles.empty() ? 6 : static_cast<int>(r.cycles.front().sample.q.size());
  out << "t";
  for (const char* v : {"q", "qd", "tau", "qm", "qdm"})
    for (int i = 1; i <= n; ++i) out << ',' << v << i;
  out << ",x,y,z,xd,yd,zd,ex,ey,ez,eox,eoy,eoz";
  for (const auto& name : region_names) out << ",s_" << name;
  for (const auto& name : region_names) out << ",in_" << name;
  out << ",removed,blend,replanned,held\n";
  out << std::setprecision(10);
  for (const auto& c : r.cycles) {
    const auto& s = c.sample;
    out << s.t;
    for (int i = 0; i < n; ++i) out << ',' << s.q[i];
    for (int i = 0; i < n; ++i) out << ',' << s.qd[i];
    for (int i = 0; i < n; ++i) out << ',' << s.tau[i];
    for (const VectorX* v : {&c.q_measured, &c.qd_measured})  // "nan": not recorded (analyze of a file without it)
      for (int i = 0; i < n; ++i) {
        if (v->size() == n)
          out << ',' << (*v)[i];
        else
          out << ",nan";
      }
    out << ',' << s.p.x() << ',' << s.p.y() << ',' << s.p.z() << ',' << s.p_d.x() << ',' << s.p_d.y() << ','
        << s.p_d.z();
    for (int i = 0; i < 6; ++i) out << ',' << c.error[i];
    for (size_t i = 0; i < region_names.size(); ++i) out << ',' << s.factor[i];
    for (size_t i = 0; i < region_names.size(); ++i) out << ',' << (s.inside[i] ? 1 : 0);
    out << ',' << c.removed << ',' << c.blend << ',' << (c.replanned ? 1 : 0) << ',' << (c.held ? 1 : 0) << '\n';
  }
}

}  // namespace singularis
