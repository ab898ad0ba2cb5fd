// ode_plant: JointTorqueCommand in -> JointState out (the ODE Plant).
//
// Lockstep (trigger on `cmd`): the state of cycle 0 is written in onActivate; the command of cycle
// k steps the plant from t_k to t_(k+1) and the state of cycle k + 1 is written. Realtime (periodic
// trigger): each period steps once with the command received since the previous one, or without
// one (the plant repeats the last command and holds past `command_timeout`).
// The published state is what the arm's sensors give (model/sensors.hpp, JointSensors, the same
// chain as singularis sim): q as the encoders measure it (quantised at `encoder_counts` per motor
// revolution, optional seeded noise) and q̇ estimated from those angles by the tracking filter
// (a robot driver's job on an arm without tachometers); the applied torque is the driver's own.
// The optional `truth` output carries the exact q and q̇, as a simulator's ground truth does, for
// the metrics component. With a `scenario`, the robot (<robot urdf>) and the plant and sensor
// settings (dt, friction, limits, <sensors>) are the scenario's, and setting those parameters as
// well is an error.
//
// The plant is also the independent witness of the command path: it counts, per command cycle,
// every command that reached it (all of them, not only the one it applied) and from which
// controller. A cycle settles 64 steps after its own (or at the last step): one with no command
// at all counts in `cycles_without_command`, one with more than one in `cycles_with_two_commands`.
// Commands from a writer outside the deployment (another deployment or program on the domain,
// whatever `source` it gives) are refused by the framework before they reach `cmd` and counted
// in `foreign_commands` (components/framework/README.md, "Who may write").
// The optional `audit` output (CommandAudit) carries, per step, the applied command's source,
// cycle and torque, the count of its cycle and the running totals (what the metrics component
// turns into the run's switch figures).
//
// The safety monitor (plant/safety.hpp, docs/plant.md): with the deployment's <safety> limits, it
// watches every command the plant applies (a joint saturated in most of a window, a torque far
// beyond its effort limit) and, when the optional `ref` input is bound (TaskReference: the reference of
// the controlled point), the position error of the controlled point (the true one). On a trip
// (monitor="on", the default) the plant ignores every later command and holds the arm (the hold
// torque g(q) - D q̇, as for a missing command) for <safety hold_time>, then ends with an error
// naming the finding (update() returns kError: the run ends non-zero, the report and the headline
// say why). monitor="report" only says what it found, at the end; "off" has no monitor.
#include "conversions.hpp"
#include "robot_component.hpp"

#include "singularis/control/scenario.hpp"
#include "singularis/model/sensors.hpp"
#include "singularis/plant/plant.hpp"
#include "singularis/plant/safety.hpp"
#include "singularis/model/dynamics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <limits>
#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class OdePlant final : public RobotComponent {
 public:
  OdePlant() {
    const PlantConfig d;
    PortOptions cmd_options;
    cmd_options.depth = 16;  // every command between two steps is counted (two writers, late ones)
    declareInput(cmd_in_, "cmd", "joint torque command, N m", cmd_options);
    PortOptions ref_options;
    ref_options.optional = true;
    declareInput(ref_in_, "ref", "the controlled point's reference (TaskReference), for the safety monitor's "
                 "tracking-error check (unbound: no such check)", ref_options);
    declareOutput(audit_out_, "audit", "per step: the applied command's source, cycle and torque, and the count of "
                  "commands per cycle (CommandAudit)");
    declareOutput(state_out_, "state", "measured joint state (encoder q, estimated q̇, applied torque)");
    declareOutput(truth_out_, "truth", "ground truth: the same joint state with the exact q and q̇ (for metrics and "
                  "tests; no controller should read it)");
    declareParameter(q0_, "q0", std::string(), "initial joint angles, rad, space-separated (without scenario; empty: 0)");
    declareParameter(dt_, "dt", d.dt, "step, s", Range<double>::above(0.0));
    declareParameter(friction_, "friction", d.friction, "viscous and Coulomb joint friction");
    declareParameter(limits_, "limits", d.limits, "joint position stops");
    const SensorConfig sd;
    declareParameter(encoder_counts_, "encoder_counts", sd.encoder_counts,
                     "encoder counts per motor revolution (0: exact q; without scenario)", Range<double>::atLeast(0.0));
    declareParameter(velocity_, "velocity", std::string(velocityName(sd.velocity)),
                     {"estimated", "difference", "exact"},
                     "published q̇: estimated from the encoders, difference + low-pass, or exact (an idealisation; "
                     "without scenario)");
    declareParameter(velocity_bandwidth_, "velocity_bandwidth", sd.velocity_bandwidth,
                     "bandwidth of the velocity estimator, rad/s (without scenario)", Range<double>::between(1.0, 1e4));
    declareParameter(noise_, "noise", sd.noise_counts, "std of the angle noise, encoder counts (without scenario)",
                     Range<double>::between(0.0, 1000.0));
    declareParameter(command_timeout_, "command_timeout", d.command_timeout,
                     "s without a command before the plant holds (realtime)", Range<double>::atLeast(0.0));
    declareParameter(duration_, "duration", 0.0, "s of simulated time, then finished (0: the scenario's, or forever)",
                     Range<double>::atLeast(0.0));
    // The counters of counters(), which a <budget> may name (test RobotComponents.
    // ThePlantDeclaresEveryCounterItReports keeps the two lists equal).
    for (const auto& [name, what] : std::initializer_list<std::pair<const char*, const char*>>{
             {"steps", "plant steps"},
             {"commands_missing", "steps without a fresh command (realtime)"},
             {"commands_late", "commands that arrived after their step"},
             {"foreign_commands", "commands refused from writers outside the deployment"},
             {"hold_steps", "steps that applied the hold torque"},
             {"timeout_hold_steps", "hold steps after the command timeout"},
             {"longest_hold_steps", "the longest run of hold steps"},
             {"nonfinite_commands", "commands with a non-finite value (never applied)"},
             {"saturated_steps", "steps in which a joint saturated"},
             {"cycles_without_command", "command cycles that got no command"},
             {"cycles_with_two_commands", "command cycles that got more than one"},
             {"source_changes", "changes of the applied command's source"},
             {"safety_trips", "whether the safety monitor tripped (1) or not (0)"},
             {"safety_trip_t", "when the safety monitor tripped, s (-1: never)"},
             {"safety_hold_steps", "steps the safety monitor held the arm"},
             {"peak_saturation_share", "the largest share of a window's steps saturated, any joint"},
             {"peak_torque_share", "the largest share of a window's steps beyond the torque ratio, any joint"},
             {"longest_tracking_excess_s", "the longest tracking-error excess of the safety monitor, s"}})
      declareCounter(name, what);
  }

  // Everything the plant would refuse at configure, checked the same way (the validator calls
  // this): the model with the scenario's payload, the plant's own checks (Plant::check: a moving
  // link without <inertial>, masses and offsets beyond the physical ranges...), the start state
  // within the limits and the sensor settings.
  void checkRobotParameters(const std::optional<Scenario>& sc, const Model& model) const override {
    checkNotGivenTwice(sc);
    const Setup s = setup(sc, model);
    try {
      Plant::check(s.model, s.cfg);
      Plant::checkState(s.model, s.cfg, s.q0, s.qd0);
      const JointSensors sensors(s.model, s.sensors, s.cfg.dt);
    } catch (const std::exception& e) {
      throw ParameterError(sc ? "scenario" : "urdf", e.what());
    }
  }

  void onConfigure() override {
    loadRobot();
    const std::optional<Scenario>& sc = scenario();
    checkNotGivenTwice(sc);
    // The robot: the scenario's (<robot urdf>, the PUMA by default) when there is one.
    const Setup s = setup(sc, buildRobot());
    const Model& model = s.model;
    plant_ = std::make_unique<Plant>(s.model, s.cfg);
    sensors_.emplace(s.model, s.sensors, s.cfg.dt);
    const VectorX& q0 = s.q0;
    const VectorX& qd0 = s.qd0;
    const PlantConfig& cfg = s.cfg;
    const double duration = s.duration;
    const int n = s.model.dof();
    plant_->reset(q0, qd0);
    q0_value_ = q0;
    qd0_value_ = qd0;
    cycles_ = duration > 0.0 ? static_cast<std::uint64_t>(std::lround(duration / cfg.dt)) : 0;
    tau_ = VectorX::Zero(n);
    bad_size_.resize(0);
    // The safety monitor, with the deployment's limits; the tracking check needs the controlled
    // point (the scenario's) and a bound `ref`.
    const framework::SafetyLimits& lim = context().safety;
    monitor_.reset();
    if (lim.monitor != framework::SafetyLimits::Monitor::kOff) {
      SafetyConfig sc_cfg;
      sc_cfg.saturation_time = lim.saturation_time;
      sc_cfg.share = lim.share;
      sc_cfg.torque_ratio = lim.torque_ratio;
      sc_cfg.torque_time = lim.torque_time;
      sc_cfg.tracking_error = lim.tracking_error;
      sc_cfg.tracking_time = lim.tracking_time;
      monitor_.emplace(sc_cfg, model.effortLimits(), cfg.dt);
      hold_steps_ = static_cast<std::uint64_t>(std::ceil(lim.hold_time / cfg.dt - 1e-9));
    }
    track_ = sc.has_value() && ref_in_.bound();
    if (track_) {
      frame_ = model.frameIndex(sc->frame);
      offset_ = sc->offset;
    }
    data_.emplace(model);
  }

  void onActivate() override {
    missing_ = late_ = hold_run_ = longest_hold_ = 0;
    without_ = two_ = source_changes_ = stragglers_ = 0;
    settled_upto_ = 0;
    tag_.fill(kNoCycle);
    count_.fill(0);
    last_source_[0] = '\0';
    if (monitor_) monitor_->reset();
    safety_held_ = 0;
    error_text_[0] = '\0';
    plant_->reset(q0_value_, qd0_value_);
    sensors_->reset(plant_->output().q, plant_->output().qd);
    publish();
  }

  UpdateCode update(const CycleInfo& cycle) noexcept override {
    const std::uint64_t step = plant_->output().step;
    cmd_in_.forEachNew([this](const msg::JointTorqueCommand& c) { countArrival(c.stamp().cycle()); });
    StepCode code;
    const msg::JointTorqueCommand* applied = nullptr;
    // After the safety monitor tripped (monitor="on"): every step holds, whatever comes.
    const bool holding = monitor_ && monitor_->tripped() && acting();
    bool judged = false;  // a command was applied this step (tau_ holds it)
    if (context().time_mode == TimeMode::kLockstep) {
      if (cycle.cycle != step) return UpdateCode::kSkipped;  // not the command of the current step
      applied = &cmd_in_.get();
      code = holding ? plant_->stepHold() : stepWith(*applied, judged);
    } else {
      // The command for this step is the one computed from the state of the previous cycle.
      if (!cmd_in_.fresh()) {
        ++missing_;
        code = holding ? plant_->stepHold() : plant_->stepNoCommand();
        judged = code == StepCode::kRepeated && last_judged_;  // the last command again
      } else {
        if (cmd_in_.get().stamp().cycle() < step) ++late_;  // computed from an older state
        applied = &cmd_in_.get();
        code = holding ? plant_->stepHold() : stepWith(*applied, judged);
      }
    }
    if (holding) {
      applied = nullptr;
      ++safety_held_;
    } else if (judged || code == StepCode::kOk) {
      last_judged_ = judged;
    }
    if (monitor_ && !monitor_->tripped()) {
      monitor_->observe(judged ? tau_ : nan_, plant_->output().t, trackingError());
      if (monitor_->tripped()) monitor_->describe(error_text_, sizeof error_text_);
    }
    // The longest run of consecutive steps that held the arm (hold_steps counts them all).
    if (code != StepCode::kOk && code != StepCode::kRepeated && code != StepCode::kFault)  // Plant::advance's hold
      longest_hold_ = std::max(longest_hold_, ++hold_run_);
    else
      hold_run_ = 0;
    sensors_->measure(plant_->output().q, plant_->output().qd);
    const bool last = cycles_ > 0 && plant_->output().step >= cycles_;
    if (last)
      settleUpTo(step);
    else if (step >= kSettleLag)
      settleUpTo(step - kSettleLag);
    if (audit_out_.bound() && !writeAudit(step, applied)) return UpdateCode::kError;
    if (!publish()) return UpdateCode::kError;
    if (code == StepCode::kFault) return UpdateCode::kError;
    // The arm has been held for hold_time since the trip (or the run is over): the run ends here.
    if (holding && (safety_held_ >= hold_steps_ || last)) return UpdateCode::kError;
    return last ? UpdateCode::kFinished : UpdateCode::kOk;
  }

  const char* errorText() const noexcept override { return error_text_; }

  void onDeactivate() override {
    // monitor="report": what it found, said once the run is over (not in a cycle).
    if (monitor_ && monitor_->tripped() && !acting())
      std::cerr << "singularis: warning: component '" << name() << "': " << error_text_
                << " (<safety monitor=\"report\">: nothing was done)\n";
  }

 private:
  // What the plant is built from: the robot (with the scenario's payload), the plant and sensor
  // settings, the start state and the run's duration.
  struct Setup {
    Model model;
    PlantConfig cfg;
    SensorConfig sensors;
    VectorX q0, qd0;
    double duration = 0.0;
  };
  Setup setup(const std::optional<Scenario>& sc, Model model) const {
    Setup s;
    const int n = model.dof();
    s.q0 = VectorX::Zero(n);
    s.qd0 = VectorX::Zero(n);
    s.duration = *duration_;
    s.cfg.dt = *dt_;
    s.cfg.friction = *friction_;
    s.cfg.limits = *limits_;
    s.cfg.command_timeout = *command_timeout_;
    s.sensors.encoder_counts = *encoder_counts_;
    parseVelocity(velocity_.value().c_str(), s.sensors.velocity);
    s.sensors.velocity_bandwidth = *velocity_bandwidth_;
    s.sensors.noise_counts = *noise_;
    if (sc) {
      s.q0 = sc->q0;
      s.qd0 = sc->qd0;
      if (sc->payload_mass > 0.0) addPointMass(model, model.frameIndex(sc->frame), sc->payload_mass, sc->payload_com);
      if (s.duration == 0.0) s.duration = sc->runDuration();
      s.cfg.dt = sc->dt;
      s.cfg.friction = sc->friction;
      s.cfg.limits = sc->limits;
      s.sensors = sc->sensors;
    } else {
      s.q0 = initialAngles(n);
    }
    s.model = std::move(model);
    return s;
  }

  // A plant setting the scenario gives may not be set here as well.
  void checkNotGivenTwice(const std::optional<Scenario>& sc) const {
    if (!sc) return;
    for (const ParameterBase* p : std::initializer_list<const ParameterBase*>{
             &q0_, &dt_, &friction_, &limits_, &encoder_counts_, &velocity_, &velocity_bandwidth_, &noise_})
      if (p->isSet())
        throw ParameterError(p->name(), "given by the scenario (" + sc->file + "); set it there, or drop the scenario");
  }

  // The initial angles of parameter q0 (without a scenario): n numbers, or empty for zeros.
  VectorX initialAngles(int n) const {
    VectorX q0 = VectorX::Zero(n);
    if (q0_->empty()) return q0;
    std::istringstream in(*q0_);
    std::string rest;
    for (int i = 0; i < n; ++i)
      if (!(in >> q0[i]) || !std::isfinite(q0[i]))
        throw ParameterError("q0", "expected " + std::to_string(n) + " numbers (rad), got '" + *q0_ + "'");
    if (in >> rest) throw ParameterError("q0", "expected " + std::to_string(n) + " numbers (rad), got '" + *q0_ + "'");
    return q0;
  }

  static constexpr std::size_t kWindow = 256;      // command cycles tracked at once
  static constexpr std::uint64_t kSettleLag = 64;  // steps after which a cycle's count is final
  static constexpr std::uint64_t kNoCycle = ~std::uint64_t{0};

  void countArrival(std::uint64_t c) noexcept {
    if (c < settled_upto_ || c >= settled_upto_ + kWindow) {  // after its cycle settled (or absurd)
      ++stragglers_;
      return;
    }
    const std::size_t i = static_cast<std::size_t>(c % kWindow);
    if (tag_[i] != c) {
      tag_[i] = c;
      count_[i] = 1;
    } else if (count_[i] < 0xffff) {
      ++count_[i];
    }
  }

  std::uint16_t countOf(std::uint64_t c) const noexcept {
    const std::size_t i = static_cast<std::size_t>(c % kWindow);
    return tag_[i] == c ? count_[i] : 0;
  }

  void settleUpTo(std::uint64_t upto) noexcept {
    for (std::uint64_t f = settled_upto_; f <= upto; ++f) {
      const std::uint16_t n = countOf(f);
      if (n == 0) ++without_;
      if (n > 1) ++two_;
      tag_[static_cast<std::size_t>(f % kWindow)] = kNoCycle;
    }
    if (upto + 1 > settled_upto_) settled_upto_ = upto + 1;
  }

  bool writeAudit(std::uint64_t step, const msg::JointTorqueCommand* applied) noexcept {
    msg::CommandAudit& a = audit_out_.sample();
    a.commands(countOf(step));
    if (applied != nullptr) {
      a.source(applied->source());
      a.command_cycle(applied->stamp().cycle());
      a.dof(applied->dof());
      a.tau() = applied->tau();
      if (last_source_[0] != '\0' && std::strncmp(last_source_, applied->source().c_str(), sizeof(last_source_)) != 0)
        ++source_changes_;
      {
        const std::size_t len = ::strnlen(applied->source().c_str(), msg::NAME_LENGTH);
        std::memcpy(last_source_, applied->source().c_str(), len);
        last_source_[len] = '\0';
      }
    } else {
      a.source("");
    }
    a.cycles_without_command(without_);
    a.cycles_with_two_commands(two_);
    a.source_changes(source_changes_);
    return audit_out_.write(step, static_cast<double>(step) * plant_->config().dt);
  }

  // Applies the command (the plant holds for a wrong size or a non-finite value); `judged`: it was
  // of the right size (tau_ holds it, for the safety monitor).
  StepCode stepWith(const msg::JointTorqueCommand& c, bool& judged) noexcept {
    judged = false;
    if (c.dof() != tau_.size()) return plant_->step(bad_size_);
    fromArray(c.tau(), tau_);
    judged = true;
    return plant_->step(tau_);
  }

  bool acting() const noexcept { return context().safety.monitor == framework::SafetyLimits::Monitor::kOn; }

  // The position error of the controlled point (the true one) from the newest reference, m; NaN
  // without a reference. FK on preallocated data: no allocation.
  double trackingError() noexcept {
    if (!track_ || !ref_in_.valid()) return std::numeric_limits<double>::quiet_NaN();
    const msg::TaskReference& r = ref_in_.get();
    const Pose X = framePose(plant_->model(), *data_, plant_->output().q, frame_);
    const Vector3d p = X * offset_;
    const Vector3d d(r.p()[0] - p.x(), r.p()[1] - p.y(), r.p()[2] - p.z());
    return d.norm();
  }

  bool publish() noexcept {
    const PlantOutput& out = plant_->output();
    msg::JointState& s = state_out_.sample();
    s.dof(static_cast<std::uint16_t>(out.q.size()));
    toArray(sensors_->q(), s.q());
    toArray(sensors_->qd(), s.qd());
    toArray(out.tau_applied, s.tau_applied());
    s.status(static_cast<std::uint16_t>(out.code));  // StepCode and PLANT_* share their values
    s.saturated(static_cast<std::uint16_t>(out.saturated));
    const double t = static_cast<double>(out.step) * plant_->config().dt;
    if (truth_out_.bound()) {
      msg::JointState& g = truth_out_.sample();
      g = s;
      toArray(out.q, g.q());
      toArray(out.qd, g.qd());
      if (!truth_out_.write(out.step, t)) return false;
    }
    return state_out_.write(out.step, t);
  }

  Input<msg::JointTorqueCommand> cmd_in_;
  Input<msg::TaskReference> ref_in_;
  std::optional<SafetyMonitor> monitor_;
  std::optional<Data> data_;  // forward kinematics of the tracking check
  bool track_ = false;
  int frame_ = 0;
  Vector3d offset_ = Vector3d::Zero();
  std::uint64_t hold_steps_ = 0, safety_held_ = 0;
  bool last_judged_ = false;
  const VectorX nan_ = VectorX::Constant(1, std::numeric_limits<double>::quiet_NaN());
  char error_text_[512] = {};
  Output<msg::JointState> state_out_, truth_out_;
  Output<msg::CommandAudit> audit_out_;
  std::array<std::uint64_t, kWindow> tag_{};
  std::array<std::uint16_t, kWindow> count_{};
  std::uint64_t settled_upto_ = 0;
  std::uint64_t without_ = 0, two_ = 0, source_changes_ = 0, stragglers_ = 0;
  char last_source_[msg::NAME_LENGTH + 1] = {};
  Parameter<std::string> q0_;
  EnumParameter velocity_;
  Parameter<double> dt_, encoder_counts_, velocity_bandwidth_, noise_, command_timeout_, duration_;
  Parameter<bool> friction_, limits_;
  std::unique_ptr<Plant> plant_;
  std::optional<JointSensors> sensors_;
  VectorX q0_value_, qd0_value_, tau_, bad_size_;
  std::uint64_t cycles_ = 0;
  std::uint64_t missing_ = 0, late_ = 0;
  std::uint64_t hold_run_ = 0, longest_hold_ = 0;  // steps

 public:
  std::vector<std::pair<std::string, double>> counters() const override {
    if (!plant_) return {};  // configure failed before the plant existed: nothing was counted
    const PlantCounters& c = plant_->counters();
    return {{"steps", static_cast<double>(c.steps)},
            {"commands_missing", static_cast<double>(missing_)},
            {"commands_late", static_cast<double>(late_)},
            {"foreign_commands", static_cast<double>(cmd_in_.foreignSamples())},
            {"hold_steps", static_cast<double>(c.hold_steps)},
            {"timeout_hold_steps", static_cast<double>(c.timeout_hold_steps)},
            {"longest_hold_steps", static_cast<double>(longest_hold_)},
            {"nonfinite_commands", static_cast<double>(c.nonfinite_commands)},
            {"saturated_steps", static_cast<double>(c.saturated_steps)},
            {"cycles_without_command", static_cast<double>(without_)},
            {"cycles_with_two_commands", static_cast<double>(two_)},
            {"source_changes", static_cast<double>(source_changes_)},
            // The safety monitor: whether it tripped (1) and when (s; -1: never), the steps it held
            // the arm since, and the longest runs it saw (s), to tell how close a run came.
            {"safety_trips", monitor_ && monitor_->tripped() ? 1.0 : 0.0},
            {"safety_trip_t", monitor_ && monitor_->tripped() ? monitor_->finding().t : -1.0},
            {"safety_hold_steps", static_cast<double>(safety_held_)},
            {"peak_saturation_share", monitor_ ? monitor_->peakSaturationShare() : 0.0},
            {"peak_torque_share", monitor_ ? monitor_->peakTorqueShare() : 0.0},
            {"longest_tracking_excess_s", monitor_ ? monitor_->longestTracking() : 0.0}};
  }
};

static_assert(static_cast<int>(StepCode::kFault) == msg::PLANT_FAULT, "StepCode and PLANT_* differ");

}  // namespace

void registerOdePlant(ComponentRegistry& registry) {
  registry.add<OdePlant>("ode_plant", "ODE rigid-body plant: torque command -> joint state");
}

}  // namespace singularis::robot
