// kinematics: JointState in -> ModelState out (computeModelState at the measured q, q̇), with the
// arm's joint observer (control/joint_observer.hpp) run on the measured angles and the joint
// state's tau_applied: one observer per arm, in the joint-state path, so that every controller
// (active or loaded for a switch) reads the same joint rate and disturbance estimate and a switch
// hands over nothing. It observes with the default friction handling, the friction model known when
// the scenario's plant has friction (as the controllers' friction_compensation defaults).
#include "conversions.hpp"
#include "robot_component.hpp"

#include "singularis/control/joint_observer.hpp"

#include <optional>
#include <tuple>
#include <utility>

namespace singularis::robot {
namespace {
using namespace framework;

class Kinematics final : public RobotComponent {
 public:
  Kinematics() {
    declareInput(state_, "state", "measured joint state (rad, rad/s; its tau_applied drives the joint observer)");
    declareOutput(model_out_, "model", "model state of the controlled point at the measured state, with the joint observer's estimates");
    declareParameter(frame_, "frame", std::string("flange"), "frame of the controlled point (with a scenario: its)");
    declareParameter(offset_, "offset", std::string("0 0 0"),
                     "controlled point in that frame, \"x y z\", m (with a scenario: its)");
  }

  void checkRobotParameters(const std::optional<Scenario>& sc, const Model& model) const override {
    (void)controlledPoint(sc, model);
  }

  void onConfigure() override {
    loadRobot();
    model_.emplace(buildRobot());
    std::tie(frame_index_, offset_value_) = controlledPoint(scenario(), *model_);
    data_.emplace(*model_);
    ControllerConfig controller;  // the friction handling the controllers apply by default
    controller.friction_compensation = scenario() ? scenario()->friction : true;
    observer_.emplace(*model_, frictionFor(controller));
    const int n = model_->dof();
    ms_ = ModelState(n);
    q_ = VectorX::Zero(n);
    qd_ = VectorX::Zero(n);
    tau_applied_ = VectorX::Zero(n);
  }
  void onActivate() override { observer_->reset(); }

  UpdateCode update(const CycleInfo&) noexcept override {
    const msg::JointState& s = state_.get();
    if (s.dof() != model_->dof()) return UpdateCode::kError;
    fromArray(s.q(), q_);
    fromArray(s.qd(), qd_);
    fromArray(s.tau_applied(), tau_applied_);
    computeModelState(*model_, *data_, q_, qd_, frame_index_, offset_value_, ms_);
    // At the state's own time (the plant's simulated or the driver's clock), not the cycle's.
    observer_->update(s.stamp().time(), tau_applied_, ms_);
    toMsg(ms_, model_out_.sample());
    return model_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  // The frame index and offset of the controlled point: the parameters', or the scenario's (a
  // parameter set as well must agree). Throws ParameterError.
  std::pair<int, Vector3d> controlledPoint(const std::optional<Scenario>& sc, const Model& model) const {
    std::string frame = *frame_;
    Vector3d offset;
    try {
      offset = parseVector3(*offset_, "offset");
    } catch (const std::invalid_argument& e) {
      const std::string why = e.what(), prefix = "parameter 'offset': ";
      throw ParameterError("offset", why.rfind(prefix, 0) == 0 ? why.substr(prefix.size()) : why);
    }
    if (sc) {
      if (frame_.isSet() && frame != sc->frame)
        throw ParameterError("frame", "'" + frame + "' is not the scenario's controlled point ('" + sc->frame + "', " +
                                          sc->file + ")");
      if (offset_.isSet() && (offset - sc->offset).norm() > 1e-12)
        throw ParameterError("offset", "'" + *offset_ + "' is not the scenario's offset (" + sc->file + ")");
      frame = sc->frame;
      offset = sc->offset;
    }
    try {
      return {model.frameIndex(frame), offset};
    } catch (const ModelError& e) {
      throw ParameterError("frame", e.what());
    }
  }

  Input<msg::JointState> state_;
  Output<msg::ModelState> model_out_;
  Parameter<std::string> frame_, offset_;
  std::optional<Model> model_;
  std::optional<Data> data_;
  std::optional<JointObserver> observer_;
  int frame_index_ = 0;
  Vector3d offset_value_ = Vector3d::Zero();
  ModelState ms_;
  VectorX q_, qd_, tau_applied_;
};

}  // namespace

void registerKinematics(ComponentRegistry& registry) {
  registry.add<Kinematics>("kinematics",
                           "joint state -> model state (pose, twist, J, J̇q̇, A, b, g; the joint observer's rate and "
                           "disturbance estimate)");
}

}  // namespace singularis::robot
