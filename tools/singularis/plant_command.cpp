// singularis plant: runs the ODE plant alone from an initial state and writes its trajectory.
//
//   singularis plant --q0 q1,..,qn [--qd0 ...] --duration S [--dt S] [--torque zero|gravity]
//                    [--friction on|off] [--limits on|off] [--urdf FILE] --csv FILE
//
// The CSV has the header t,q1..qn,qd1..qdn and one row per step, the initial state at t = 0 first
// (rows = ceil(duration / dt) + 1). --torque gravity commands the model's g(q) at every step.
// The file is written to a temporary file next to FILE and renamed at the end, so a failed run
// leaves no partial output; a FILE that is not a regular file (a device, a directory) is refused
// before the run (framework/atomic_file.hpp). A one-line summary goes to stdout. The CSV's
// largest possible size (every number at its longest) is checked against kMaxCsvBytes before the
// run starts.
#include <signal.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "args.hpp"
#include "output_path.hpp"
#include "stop_signals.hpp"
#include "commands.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/model/dynamics.hpp"
#include "singularis/framework/component.hpp"
#include "singularis/plant/plant.hpp"
#include "singularis/plant/safety.hpp"

namespace singularis::cli {
namespace {

using framework::SafetyLimits;

constexpr double kMaxSteps = 1e8;

// SIGINT or SIGTERM during the run: the loop stops, and the temporary file is removed on the way out.
// The largest CSV a run may write: 1 GiB, far more than any plot or comparison needs (a 60 s run
// at 1 ms of the 6-joint arm is at most 20 MB) and little enough that a mistyped --duration or --dt
// cannot fill the disk.
constexpr double kMaxCsvBytes = 1024.0 * 1024.0 * 1024.0;
// The longest text of one number written with %.17g: "-1.2345678901234567e-308", plus its comma.
constexpr int kMaxFieldBytes = 25;

bool parseSwitch(const Args& args, const std::string& name, bool fallback) {
  if (!args.has(name)) return fallback;
  return parseChoice(args.get(name), {"on", "off"}, name) == "on";
}

void writeRow(std::FILE* f, double t, const VectorX& q, const VectorX& qd) {
  std::fprintf(f, "%.17g", t);
  for (Eigen::Index i = 0; i < q.size(); ++i) std::fprintf(f, ",%.17g", q[i]);
  for (Eigen::Index i = 0; i < qd.size(); ++i) std::fprintf(f, ",%.17g", qd[i]);
  std::fputc('\n', f);
}

}  // namespace

int runPlantCommand(int argc, char** argv) {
  const Args args(argc, argv, 2, verbSpec("plant"));
  checkOutputPaths(args, {"csv"});  // before anything runs: an existing file needs --overwrite
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");

  // Every argument is checked before the model is loaded or a file is created.
  const std::string q0_text = args.get("q0");
  const double duration = parseNumber(args.get("duration"), "duration");
  if (!(duration > 0.0))
    throw UsageError("--duration: expected a number of seconds > 0, got '" + args.get("duration") + "'");
  PlantConfig config;
  if (args.has("dt")) {
    config.dt = parseNumber(args.get("dt"), "dt");
    if (!(config.dt > 0.0 && config.dt <= 0.01))
      throw UsageError("--dt: expected a step in seconds in (0, 0.01], got '" + args.get("dt") + "'");
  }
  const double steps_real = std::ceil(duration / config.dt - 1e-9);
  if (!(steps_real <= kMaxSteps))
    throw UsageError("--duration/--dt: " + args.get("duration") + " s at dt " + std::to_string(config.dt) +
                     " s is more than 1e8 steps");
  const long steps = std::max(1L, static_cast<long>(steps_real));
  const bool gravity_torque = parseChoice(args.getOr("torque", "zero"), {"zero", "gravity"}, "torque") == "gravity";
  config.friction = parseSwitch(args, "friction", true);
  config.limits = parseSwitch(args, "limits", true);
  // The safety monitor (docs/plant.md): on by default, as in a deployment.
  const std::string safety = parseChoice(args.getOr("safety", "on"), {"on", "report", "off"}, "safety");
  const std::string csv = args.get("csv");
  framework::checkOutputFile(csv, "--csv");  // before anything runs: a device or a directory is refused

  // A model the plant cannot load or simulate is an error of --urdf.
  const std::string urdf = args.getOr("urdf", defaultUrdfPath());
  Model model;
  try {
    model = buildModelFromUrdfFile(urdf);
  } catch (const ModelError& e) {
    throw UsageError(std::string("--urdf: ") + e.what());
  }
  const int n = model.dof();
  const double rows = static_cast<double>(steps) + 1.0;  // the initial state, then one row per step
  const double row_bytes = (1.0 + 2.0 * n) * kMaxFieldBytes;
  if (rows * row_bytes > kMaxCsvBytes) {
    char why[256];
    std::snprintf(why, sizeof why,
                  "--duration/--dt: %s s at dt %g s is %.0f rows of up to %.0f bytes (%.3g GB), more than the 1 GiB "
                  "the CSV may have: shorten --duration or raise --dt",
                  args.get("duration").c_str(), config.dt, rows, row_bytes, rows * row_bytes / 1e9);
    throw UsageError(why);
  }
  const VectorX q0 = parseVector(q0_text, n, "q0");
  const VectorX qd0 = args.has("qd0") ? parseVector(args.get("qd0"), n, "qd0") : VectorX(VectorX::Zero(n));
  if (config.limits)
    for (int i = 0; i < n; ++i)
      if (q0[i] < model.bodies[i].lower || q0[i] > model.bodies[i].upper)
        throw UsageError("--q0: value " + std::to_string(i + 1) + " (" + std::to_string(q0[i]) +
                         " rad) is outside the limits of " + model.bodies[i].joint_name + " [" +
                         std::to_string(model.bodies[i].lower) + ", " + std::to_string(model.bodies[i].upper) +
                         "] (use --limits off to allow it)");

  std::unique_ptr<Plant> plant_ptr;
  try {
    plant_ptr = std::make_unique<Plant>(model, config);
  } catch (const PlantError& e) {
    throw UsageError(std::string("--urdf: ") + e.what());
  }
  Plant& plant = *plant_ptr;
  plant.reset(q0, qd0);
  // The deployments' default limits; no reference here, so no tracking check.
  SafetyMonitor monitor(SafetyConfig{}, model.effortLimits(), config.dt);
  const SafetyLimits hold_limits;
  const long hold_steps = static_cast<long>(std::ceil(hold_limits.hold_time / config.dt - 1e-9));
  long held = 0;
  Data data(model);
  const VectorX zero = VectorX::Zero(n);
  VectorX tau = VectorX::Zero(n);

  installStopSignals();
  framework::AtomicOutputFile out(csv, "--csv");
  std::FILE* f = out.stream();
  std::fprintf(f, "t");
  for (int i = 1; i <= n; ++i) std::fprintf(f, ",q%d", i);
  for (int i = 1; i <= n; ++i) std::fprintf(f, ",qd%d", i);
  std::fputc('\n', f);
  writeRow(f, 0.0, plant.output().q, plant.output().qd);
  for (long s = 0; s < steps; ++s) {
    if (const int sig = stopSignal(); sig != 0)
      throw std::runtime_error(std::string("stopped by ") + stopSignalName(sig) + " at t = " +
                               std::to_string(plant.output().t) + " s: nothing written to " + csv);
    if (gravity_torque) inverseDynamics(model, data, plant.output().q, zero, zero, tau);
    const bool holding = safety == "on" && monitor.tripped();
    if ((holding ? plant.stepHold() : plant.step(tau)) == StepCode::kFault)
      throw std::runtime_error("the simulation diverged at t = " + std::to_string(plant.output().t) + " s");
    writeRow(f, plant.output().t, plant.output().q, plant.output().qd);
    if (safety != "off" && !monitor.tripped()) monitor.observe(tau, plant.output().t, std::nan(""));
    // A trip: the arm is held for the deployments' hold time, then the run fails (nothing written).
    if (holding && ++held >= hold_steps)
      throw std::runtime_error(monitor.describe() + "; the arm was held for " + std::to_string(hold_limits.hold_time) +
                               " s: nothing written to " + csv + " (--safety report only reports it)");
  }
  if (safety == "on" && monitor.tripped())
    throw std::runtime_error(monitor.describe() + ": the run ended while the arm was held: nothing written to " + csv);
  if (safety == "report" && monitor.tripped())
    std::fprintf(stderr, "singularis plant: warning: %s (--safety report: nothing was done)\n", monitor.describe().c_str());
  out.commit();

  const PlantCounters& c = plant.counters();
  std::printf(
      "plant: %ld steps of %g s (t = %g s), torque %s, friction %s, limits %s; %llu saturated steps; wrote %s\n", steps,
      config.dt, plant.output().t, gravity_torque ? "gravity" : "zero", config.friction ? "on" : "off",
      config.limits ? "on" : "off", static_cast<unsigned long long>(c.saturated_steps), csv.c_str());
  return 0;
}

}  // namespace singularis::cli
