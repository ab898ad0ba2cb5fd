// osc_controller: ModelState + RegionState + TaskReference in -> JointTorqueCommand out
// (OperationalSpaceController with the law named by the `law` parameter).
//
// Taking over at a switch (bumpless transfer): the law's memory of the regions (exit damping, entry
// times) is reset by onActivate and rebuilt from the live state at the first update. The friction
// handling's estimates (the joint rate, the disturbance estimate) are not the controller's: they
// are the arm's joint observer's, in the model state (kinematics), the same for every controller,
// so nothing of them is handed over. What would jump is the torque: two laws give different
// torques at the same state (inside a singular region they differ by design). So at a take-over the
// controller reads the torque the plant applied in the last step (`state`: the plant's joint state,
// tau_applied) and starts from it (industrial bumpless transfer: the incoming controller starts
// from the actuator's value): the difference d0 = tau_applied - tau_law(k) is added to the output
// and faded out over `transfer_time` with a quintic smoothstep (zero slope and curvature at both
// ends), so tau(k) = tau_applied. Without `state` bound, or with transfer_time 0, the new law's
// torque is used at once. A controller activated when the deployment starts does not fade: there
// is nothing to take over.
#include "conversions.hpp"
#include "robot_component.hpp"

#include <memory>
#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class OscController final : public RobotComponent {
 public:
  OscController() {
    const ControllerConfig d;
    declareInput(model_in_, "model", "model state");
    declareInput(regions_in_, "regions", "singular regions");
    declareInput(ref_in_, "ref", "task reference");
    declareInput(state_in_, "state", "joint state from the plant (its tau_applied starts a bumpless take-over)",
                 PortOptions::optionalInput());
    declareOutput(cmd_out_, "cmd", "joint torque command, N m", PortOptions::commandOutput());
    declareParameter(law_, "law", controlLawName(d.law), controlLawNames(), "control law");
    // Gains within what a 1 kHz loop can apply at all: a stiffness kp is a squared natural
    // frequency, and kp = 1e6 1/s^2 is omega = 1000 rad/s, one radian per 1 ms cycle, the edge of
    // discrete stability (the safety monitor stops such a loop: deploy.takeover); damping up to
    // 2e3 1/s (2/h: a discrete velocity loop beyond it overshoots every cycle). A larger value is a
    // typo or an attack, refused as a parameter (validate, configure, a load request). The
    // defaults are 400 and 40.
    const Range<double> stiffness = Range<double>::between(0.0, 1e6), damping = Range<double>::between(0.0, 2e3);
    declareParameter(kp_position_, "kp_position", d.kp_position.x(), "position stiffness, 1/s^2", stiffness);
    declareParameter(kv_position_, "kv_position", d.kv_position.x(), "position damping, 1/s", damping);
    declareParameter(kp_orientation_, "kp_orientation", d.kp_orientation.x(), "orientation stiffness, 1/s^2",
                     stiffness);
    declareParameter(kv_orientation_, "kv_orientation", d.kv_orientation.x(), "orientation damping, 1/s", damping);
    declareParameter(null_damping_, "null_damping", d.null_damping, "null-space joint damping, 1/s", damping);
    declareParameter(friction_compensation_, "friction_compensation", d.friction_compensation,
                     "feed the modelled joint friction forward (with a scenario: by default when its plant has "
                     "friction, as the kinematics' joint observer assumes)");
    declareParameter(friction_handling_, "friction_handling", frictionHandlingName(d.friction),
                     frictionHandlingNames(), "friction handling and disturbance observer (docs/method.md)");
    declareParameter(torque_limit_fraction_, "torque_limit_fraction", d.torque_limit_fraction,
                     "clamp at this fraction of the effort limits (0: off)", Range<double>::between(0.0, 1.0));
    declareParameter(transfer_time_, "transfer_time", 0.3,
                     "s over which the torque applied before a take-over is faded into this law's (0: no fade)",
                     Range<double>::between(0.0, 10.0));
  }

  void onConfigure() override {
    loadRobot();
    model_.emplace(buildRobot());
    ControllerConfig cfg;
    if (!parseControlLaw(law_.value(), cfg.law)) throw std::invalid_argument("unknown law '" + law_.value() + "'");
    cfg.kp_position = Vector3d::Constant(*kp_position_);
    cfg.kv_position = Vector3d::Constant(*kv_position_);
    cfg.kp_orientation = Vector3d::Constant(*kp_orientation_);
    cfg.kv_orientation = Vector3d::Constant(*kv_orientation_);
    cfg.null_damping = *null_damping_;
    cfg.friction_compensation =
        friction_compensation_.isSet() || !scenario() ? *friction_compensation_ : scenario()->friction;
    if (!parseFrictionHandling(friction_handling_.value(), cfg.friction))
      throw std::invalid_argument("unknown friction_handling '" + friction_handling_.value() + "'");
    cfg.torque_limit_fraction = *torque_limit_fraction_;
    controller_.emplace(*model_, cfg);
    dof_ = model_->dof();
    ms_ = ModelState(dof_);
    rs_ = RegionState();
    sizeRegionState(rs_, dof_);
    tau_ = VectorX::Zero(dof_);
    tau_applied_ = VectorX::Zero(dof_);
    offset_ = VectorX::Zero(dof_);
    cmd_out_.sample().source(name());
    // The trajectory's exit re-planner follows the active controller's law (replan=auto).
    cmd_out_.sample().law(law_.value());
    toMsg(replanConfigFor(cfg), cmd_out_.sample().replan());
  }
  void onActivate() override {
    controller_->reset();
    fading_ = take_over_ = false;
  }
  void onTakeOver(const CycleInfo&) noexcept override {
    const msg::JointState& s = state_in_.get();
    take_over_ = *transfer_time_ > 0.0 && state_in_.valid() && s.dof() == dof_;
    if (take_over_) fromArray(s.tau_applied(), tau_applied_);
  }

  UpdateCode update(const CycleInfo& cycle) noexcept override {
    const msg::ModelState& m = model_in_.get();
    if (m.dof() != dof_ || regions_in_.get().dof() != dof_) return UpdateCode::kError;
    fromMsg(m, ms_);
    fromMsg(regions_in_.get(), rs_);
    fromMsg(ref_in_.get(), ref_);
    controller_->update(cycle.time, ms_, rs_, ref_, tau_, cs_);
    if (take_over_) {
      take_over_ = false;
      offset_ = tau_applied_ - tau_;
      fade_start_ = cycle.time;
      fading_ = offset_.allFinite();
    }
    if (fading_) {
      const double x = (cycle.time - fade_start_) / *transfer_time_;
      if (x >= 1.0) {
        fading_ = false;
      } else {
        const double w = 1.0 - x * x * x * (10.0 + x * (-15.0 + 6.0 * x));  // 1 - quintic smoothstep
        tau_ += w * offset_;
      }
    }
    toMsg(tau_, cs_, cmd_out_.sample());
    return cmd_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::ModelState> model_in_;
  Input<msg::RegionState> regions_in_;
  Input<msg::TaskReference> ref_in_;
  Input<msg::JointState> state_in_;
  Output<msg::JointTorqueCommand> cmd_out_;
  EnumParameter law_, friction_handling_;
  Parameter<double> kp_position_, kv_position_, kp_orientation_, kv_orientation_, null_damping_, torque_limit_fraction_;
  Parameter<bool> friction_compensation_;
  Parameter<double> transfer_time_;
  std::optional<Model> model_;
  std::optional<OperationalSpaceController> controller_;
  int dof_ = 0;
  ModelState ms_;
  RegionState rs_;
  TaskReference ref_;
  ControllerStatus cs_;
  VectorX tau_;
  // Take-over: the torque applied before it, and the offset being faded out since fade_start_.
  VectorX tau_applied_, offset_;
  bool take_over_ = false, fading_ = false;
  double fade_start_ = 0.0;
};

}  // namespace

void registerOscController(ComponentRegistry& registry) {
  registry.add<OscController>("osc_controller", "operational-space controller (law chosen by parameter)");
}

}  // namespace singularis::robot
