// region_detector: ModelState in -> RegionState out (makeSingularityModel's detector).
#include "conversions.hpp"
#include "robot_component.hpp"

#include "singularis/control/regions.hpp"

#include <memory>
#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class RegionDetectorComponent final : public RobotComponent {
 public:
  RegionDetectorComponent() {
    const RegionDetectorConfig d;
    declareInput(model_in_, "model", "model state");
    declareOutput(regions_out_, "regions", "singular regions: factors, activity, directions");
    declareParameter(model_, "model", singularityModelName(d.model), {"puma", "svd"},
                     "singularity model: the PUMA's analytic factors (an error on a robot they do not fit) or "
                     "the generic SVD of J");
    declareParameter(wrist_, "wrist", d.wrist, "wrist threshold on |sin q5|", Range<double>::above(0.0));
    declareParameter(elbow_, "elbow", d.elbow, "elbow threshold, m", Range<double>::above(0.0));
    declareParameter(shoulder_, "shoulder", d.shoulder, "shoulder threshold, m", Range<double>::above(0.0));
    declareParameter(hysteresis_, "hysteresis", d.hysteresis, "exit at s0 (1 + hysteresis)",
                     Range<double>::between(0.0, 1.0));
    declareParameter(svd_threshold_, "svd_threshold", d.svd_threshold, "generic robots: sigma_min/sigma_max threshold",
                     Range<double>::above(0.0));
  }

  void checkRobotParameters(const std::optional<Scenario>& sc, const Model& model) const override {
    try {
      (void)makeSingularityModel(model, config(sc));
    } catch (const ParameterError&) {
      throw;
    } catch (const std::exception& e) {
      throw ParameterError(sc ? "scenario" : "model", e.what());
    }
  }

  void onConfigure() override {
    loadRobot();
    const Model model = buildRobot();
    detector_ = makeSingularityModel(model, config(scenario()));
    dof_ = model.dof();
    ms_ = ModelState(dof_);
    rs_ = RegionState();
    sizeRegionState(rs_, dof_);
  }
  void onActivate() override { detector_->reset(); }

  UpdateCode update(const CycleInfo&) noexcept override {
    const msg::ModelState& m = model_in_.get();
    if (m.dof() != dof_) return UpdateCode::kError;
    fromMsg(m, ms_);
    detector_->update(ms_, rs_);
    toMsg(rs_, dof_, regions_out_.sample());
    return regions_out_.write() ? UpdateCode::kOk : UpdateCode::kError;
  }

 private:
  // The detector settings: the parameters', or the scenario's <regions> (its defaults when it has
  // none), which a parameter set as well must agree with. Throws ParameterError.
  RegionDetectorConfig config(const std::optional<Scenario>& sc) const {
    RegionDetectorConfig cfg;
    parseSingularityModel(model_.value(), cfg.model);
    cfg.wrist = *wrist_;
    cfg.elbow = *elbow_;
    cfg.shoulder = *shoulder_;
    cfg.hysteresis = *hysteresis_;
    cfg.svd_threshold = *svd_threshold_;
    if (sc) {
      const RegionDetectorConfig& s = sc->regions;
      const auto agree = [&](const ParameterBase& p, bool same) {
        if (p.isSet() && !same)
          throw ParameterError(p.name(), p.valueText() + " is not the scenario's (" + sc->file + " <regions>); set it there");
      };
      agree(model_, cfg.model == s.model);
      agree(wrist_, cfg.wrist == s.wrist);
      agree(elbow_, cfg.elbow == s.elbow);
      agree(shoulder_, cfg.shoulder == s.shoulder);
      agree(hysteresis_, cfg.hysteresis == s.hysteresis);
      agree(svd_threshold_, cfg.svd_threshold == s.svd_threshold);
      cfg = s;
    }
    return cfg;
  }

  Input<msg::ModelState> model_in_;
  Output<msg::RegionState> regions_out_;
  EnumParameter model_;
  Parameter<double> wrist_, elbow_, shoulder_, hysteresis_, svd_threshold_;
  std::unique_ptr<SingularityModel> detector_;
  int dof_ = 0;
  ModelState ms_;
  RegionState rs_;
};

}  // namespace

void registerRegionDetector(ComponentRegistry& registry) {
  registry.add<RegionDetectorComponent>("region_detector", "model state -> singular regions");
}

}  // namespace singularis::robot
