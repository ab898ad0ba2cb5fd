// trajectory: ModelState + RegionState in -> TaskReference out (TrajectoryGenerator over the
// scenario's moves, with the exit re-planner).
//
// The trajectory starts at the controlled point's pose at the scenario's initial joint state
// (as `singularis sim` starts it from the plant's state before the first cycle, unquantised).
#include "common.hpp"
#include "conversions.hpp"

#include "singularis/control/scenario.hpp"

#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class Trajectory final : public Component {
 public:
  Trajectory() {
    declareInput(model_in_, "model", "model state");
    declareInput(regions_in_, "regions", "singular regions");
    declareOutput(ref_out_, "ref", "task reference");
    declareParameter(scenario_, "scenario", std::string("wrist-crossing"),
                     "scenario (name or path) giving the robot, start state, controlled point and moves");
    declareParameter(replan_, "replan", "auto", {"auto", "on", "off"},
                     "exit re-planning (auto: as the control law `law` does)");
    declareParameter(law_, "law", "paper", controlLawNames(), "control law that `replan=auto` follows");
  }

  void onConfigure() override {
    const Scenario sc = loadScenario(context().resolvePath(*scenario_));
    ControlLaw law = ControlLaw::Paper;
    parseControlLaw(law_.value(), law);
    ReplanConfig rcfg = replanConfigFor(law);
    if (replan_.value() != "auto") rcfg.enabled = replan_.value() == "on";
    generator_.emplace(rcfg);
    const Model model = buildModelFromUrdfFile(sc.urdf);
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
    generator_->update(cycle.time, ms_, rs_, ref_, gs_);
    toMsg(ref_, gs_, ref_out_.sample());
    return ref_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  Input<msg::ModelState> model_in_;
  Input<msg::RegionState> regions_in_;
  Output<msg::TaskReference> ref_out_;
  Parameter<std::string> scenario_;
  EnumParameter replan_, law_;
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
