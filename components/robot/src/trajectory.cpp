// trajectory: ModelState + RegionState in -> TaskReference out (TrajectoryGenerator over the
// scenario's moves, with the exit re-planner).
//
// The trajectory starts at the controlled point's pose at the scenario's initial joint state
// (as `singularis sim` starts it from the plant's state before the first cycle, unquantised).
//
// Exit re-planning follows the active controller (replan=auto): every controller states on its
// command the re-planning its law wants (JointTorqueCommand.replan), and the trajectory, reading the
// command topic on its optional `command` input, uses the newest command's. Across a controller
// switch it therefore re-plans as the controller now in charge does. Before the first command (the
// first cycle) nothing is re-planned; no exit can happen then.
#include "conversions.hpp"
#include "robot_component.hpp"

#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class Trajectory final : public RobotComponent {
 public:
  Trajectory() {
    declareInput(model_in_, "model", "model state");
    declareInput(regions_in_, "regions", "singular regions");
    declareInput(cmd_in_, "command",
                 "the controllers' command topic: the active controller's law decides the exit re-planning "
                 "(replan=auto)");
    declareOutput(ref_out_, "ref", "task reference");
    declareParameter(replan_, "replan", "auto", {"auto", "paper", "off"},
                     "exit re-planning: as the active controller's law asks (auto), always the paper's, or never");
  }

  void checkRobotParameters(const std::optional<Scenario>& sc, const Model&) const override { needScenario(sc); }

  void onConfigure() override {
    loadRobot();
    const Scenario& sc = requireScenario();
    ReplanConfig rcfg;  // auto: nothing until the first command; off: never
    if (replan_.value() == "paper") rcfg = replanConfigFor(ControlLaw::Paper);
    generator_.emplace(rcfg);
    const Model model = buildRobot();
    Data data(model);
    ModelState ms0(model.dof());
    computeModelState(model, data, sc.q0, sc.qd0, model.frameIndex(sc.frame), sc.offset, ms0);
    X_WE0_ = ms0.X_WE;
    moves_ = sc.moves;
    dof_ = model.dof();
    ms_ = ModelState(dof_);
    rs_ = RegionState();
    sizeRegionState(rs_, dof_);
  }
  void onActivate() override { generator_->start(0.0, X_WE0_, moves_); }

  UpdateCode update(const CycleInfo& cycle) noexcept override {
    const msg::ModelState& m = model_in_.get();
    if (m.dof() != dof_ || regions_in_.get().dof() != dof_) return UpdateCode::kError;
    fromMsg(m, ms_);
    fromMsg(regions_in_.get(), rs_);
    if (replan_.index() == 0 && cmd_in_.valid()) {
      fromMsg(cmd_in_.get().replan(), replan_cfg_);
      generator_->setReplan(replan_cfg_);
    }
    generator_->update(cycle.time, ms_, rs_, ref_, gs_);
    toMsg(ref_, gs_, ref_out_.sample());
    return ref_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::ModelState> model_in_;
  Input<msg::RegionState> regions_in_;
  Input<msg::JointTorqueCommand> cmd_in_;
  Output<msg::TaskReference> ref_out_;
  EnumParameter replan_;
  ReplanConfig replan_cfg_;
  std::optional<TrajectoryGenerator> generator_;
  Pose X_WE0_;
  std::vector<Move> moves_;
  int dof_ = 0;
  ModelState ms_;
  RegionState rs_;
  TaskReference ref_;
  GeneratorStatus gs_;
};

}  // namespace

void registerTrajectory(ComponentRegistry& registry) {
  registry.add<Trajectory>("trajectory", "task reference over a scenario's moves, with exit re-planning");
}

}  // namespace singularis::robot
