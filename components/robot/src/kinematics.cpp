// kinematics: JointState in -> ModelState out (computeModelState at the measured q, q̇).
#include "conversions.hpp"
#include "robot_component.hpp"

#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class Kinematics final : public RobotComponent {
 public:
  Kinematics() {
    declareInput(state_, "state", "measured joint state (rad, rad/s)");
    declareOutput(model_out_, "model", "model state of the controlled point at the measured state");
    declareParameter(frame_, "frame", std::string("flange"), "frame of the controlled point (with a scenario: its)");
    declareParameter(offset_, "offset", std::string("0 0 0"),
                     "controlled point in that frame, \"x y z\", m (with a scenario: its)");
  }

  void onConfigure() override {
    loadRobot();
    model_.emplace(buildRobot());
    std::string frame = *frame_;
    offset_value_ = parseVector3(*offset_, "offset");
    if (const auto& sc = scenario()) {
      // The controlled point is the scenario's; setting it here as well must agree.
      if (frame_.isSet() && frame != sc->frame)
        throw std::invalid_argument("parameter 'frame': '" + frame + "' is not the scenario's controlled point ('" +
                                    sc->frame + "', " + sc->file + ")");
      if (offset_.isSet() && (offset_value_ - sc->offset).norm() > 1e-12)
        throw std::invalid_argument("parameter 'offset': '" + *offset_ + "' is not the scenario's offset (" + sc->file + ")");
      frame = sc->frame;
      offset_value_ = sc->offset;
    }
    frame_index_ = model_->frameIndex(frame);
    data_.emplace(*model_);
    const int n = model_->dof();
    ms_ = ModelState(n);
    q_ = VectorX::Zero(n);
    qd_ = VectorX::Zero(n);
  }

  UpdateCode update(const CycleInfo&) noexcept override {
    const msg::JointState& s = state_.get();
    if (s.dof() != model_->dof()) return UpdateCode::kError;
    fromArray(s.q(), q_);
    fromArray(s.qd(), qd_);
    computeModelState(*model_, *data_, q_, qd_, frame_index_, offset_value_, ms_);
    toMsg(ms_, model_out_.sample());
    return model_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::JointState> state_;
  Output<msg::ModelState> model_out_;
  Parameter<std::string> frame_, offset_;
  std::optional<Model> model_;
  std::optional<Data> data_;
  int frame_index_ = 0;
  Vector3d offset_value_ = Vector3d::Zero();
  ModelState ms_;
  VectorX q_, qd_;
};

}  // namespace

void registerKinematics(ComponentRegistry& registry) {
  registry.add<Kinematics>("kinematics", "joint state -> model state (pose, twist, J, J̇q̇, A, b, g)");
}

}  // namespace singularis::robot
