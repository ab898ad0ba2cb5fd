// metrics: true joint state + command + reference + regions in -> the run's metrics JSON.
//
// The observer of a deployment: for every cycle k it records what `singularis sim` records (the
// true q and q̇ from the plant's `truth` output, the commanded τ, the reference, the region
// factors and activity the controllers saw) into storage sized at configure time, and when the
// deployment stops it computes the metrics of the method (components/control/metrics.hpp) and
// writes them to `file` (declared as the run's result file: `singularis deploy --metrics FILE`
// sets it). Nothing is allocated, locked or printed per cycle.
//
// A cycle that never completed (realtime: a sample lost or a command that never came) is
// interpolated between its neighbours, so that the samples stay uniformly spaced, and counted
// (`gaps` in the log line at the end). In lockstep there are none (lossless observer inputs).
//
// Controller switches, from the plant's side (its optional `audit` input, CommandAudit, and the
// deployment's switch replies on `switches`): see singularis/robot/switch_figures.hpp, shared with
// `singularis analyze`; the per-cycle sample and the gap filling are singularis/robot/cycle_sample.hpp.

#include "singularis/framework/atomic_file.hpp"
#include "conversions.hpp"
#include "robot_component.hpp"

#include "singularis/control/metrics.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/robot/cycle_sample.hpp"
#include "singularis/robot/switch_figures.hpp"
#include "singularis/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace singularis::robot {
namespace {
using namespace framework;

// The control laws whose commands the run applied, in order of first appearance (the controller's
// name in the metrics: "paper", or "paper,dls" after a switch). Fixed storage: noting a law in
// update() does not allocate.
class LawNames {
 public:
  // The law's index among the noted ones (-1: an empty or too long name, or more than kMax laws).
  int note(const char* law) noexcept {
    const std::size_t n = std::strlen(law);
    if (n == 0 || n >= kLength) return -1;
    for (std::size_t i = 0; i < count_; ++i)
      if (std::strcmp(law, names_[i].data()) == 0) return static_cast<int>(i);
    if (count_ == kMax) return -1;
    std::memcpy(names_[count_].data(), law, n + 1);
    return static_cast<int>(count_++);
  }
  std::string label() const {
    std::string s;
    for (std::size_t i = 0; i < count_; ++i) s += (i ? "," : "") + std::string(names_[i].data());
    return s;
  }

 private:
  static constexpr std::size_t kMax = 8, kLength = 64;
  std::array<std::array<char, kLength>, kMax> names_{};
  std::size_t count_ = 0;
};

class MetricsRecorder final : public RobotComponent {
 public:
  MetricsRecorder() {
    declareInput(truth_in_, "truth", "true joint state (the plant's `truth` output)", PortOptions::losslessInput(64));
    declareInput(cmd_in_, "cmd", "the torque command applied in the cycle", PortOptions::losslessInput(64));
    declareInput(ref_in_, "ref", "task reference", PortOptions::losslessInput(64));
    declareInput(regions_in_, "regions", "singular regions", PortOptions::losslessInput(64));
    PortOptions audit = PortOptions::losslessInput(64);
    audit.optional = true;
    declareInput(audit_in_, "audit", "the plant's account of the commands of each step (CommandAudit)", audit);
    PortOptions replies = PortOptions::optionalInput();
    replies.depth = 256;
    declareInput(replies_in_, "switches", "the deployment's switch replies (topic singularis/switch/reply)", replies);
    declareParameter(file_, "file", std::string(), "where the metrics JSON is written at the end (empty: nowhere)",
                     ParameterRole::kResultFile);
  }

  const std::optional<Metrics>& metrics() const { return metrics_; }

  void checkRobotParameters(const std::optional<Scenario>& sc, const Model&) const override { needScenario(sc); }

  void onConfigure() override {
    loadRobot();
    scenario_value_ = requireScenario();
    const Scenario& sc = scenario_value_;
    model_.emplace(buildRobot());
    data_.emplace(*model_);
    const int n = model_->dof();
    frame_ = model_->frameIndex(sc.frame);
    J_ = Matrix6X::Zero(6, n);
    const auto cycles = static_cast<std::size_t>(std::lround(sc.runDuration() / sc.dt));
    samples_.assign(cycles, CycleSample{});
    for (CycleSample& s : samples_) {
      s.q = VectorX::Zero(n);
      s.qd = VectorX::Zero(n);
      s.tau = VectorX::Zero(n);
    }
    have_.assign(cycles, 0);
    law_.assign(cycles, -1);
    switches_.configure(cycles, n);
    metrics_.reset();
  }

  void onActivate() override {
    std::fill(have_.begin(), have_.end(), 0);
    std::fill(law_.begin(), law_.end(), -1);
    laws_ = {};
    switches_.reset();
    overflow_ = 0;
    metrics_.reset();
  }

  UpdateCode update(const CycleInfo& cycle) noexcept override {
    if (cycle.cycle >= samples_.size()) {
      ++overflow_;
      return UpdateCode::kOk;
    }
    if (!fillCycleSample(*model_, *data_, frame_, scenario_value_.offset,
                         static_cast<double>(cycle.cycle) * scenario_value_.dt, truth_in_.get(), cmd_in_.get(),
                         ref_in_.get(), regions_in_.get(), J_, samples_[cycle.cycle]))
      return UpdateCode::kError;
    have_[cycle.cycle] = 1;
    if (cmd_in_.valid()) law_[cycle.cycle] = static_cast<signed char>(laws_.note(cmd_in_.get().law().c_str()));
    replies_in_.forEachNew([this](const msg::SwitchReply& r) { switches_.recordReply(r); });
    if (audit_in_.valid() && audit_in_.cycle() == cycle.cycle) switches_.recordAudit(audit_in_.get());
    return UpdateCode::kOk;
  }

  void onDeactivate() override {
    std::size_t last = 0, recorded = 0;
    for (std::size_t k = 0; k < have_.size(); ++k)
      if (have_[k]) {
        last = k + 1;
        ++recorded;
      }
    if (recorded == 0) return;
    std::vector<CycleSample> samples(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(last));
    std::vector<unsigned char> have(have_.begin(), have_.begin() + static_cast<std::ptrdiff_t>(last));
    const std::size_t gaps = fillGaps(samples, have, scenario_value_.dt);
    markSwitches(samples, have, law_);
    metrics_ = computeMetrics(metricsInputFor(scenario_value_, *model_, laws_.label(), samples));
    if (gaps > 0 || last < samples_.size())
      std::cerr << "singularis: metrics '" << context().name << "': " << recorded << " of " << samples_.size()
                << " cycles recorded, " << gaps << " gaps filled, " << overflow_ << " past the scenario's end\n";
    if (switches_.repliesDropped() > 0)
      std::cerr << "singularis: metrics '" << context().name << "': " << switches_.repliesDropped()
                << " switch replies beyond the first " << SwitchFigures::maxReplies() << " not recorded\n";
    if (file_->empty()) return;
    writeFileAtomically(*file_, switches_.appendTo(metricsToJson(*metrics_), audit_in_.bound()) + "\n");
  }

 private:
  Input<msg::JointState> truth_in_;
  Input<msg::JointTorqueCommand> cmd_in_;
  Input<msg::TaskReference> ref_in_;
  Input<msg::RegionState> regions_in_;
  Input<msg::CommandAudit> audit_in_;
  Input<msg::SwitchReply> replies_in_;
  Parameter<std::string> file_;
  LawNames laws_;
  Scenario scenario_value_;
  std::optional<Model> model_;
  std::optional<Data> data_;
  int frame_ = 0;
  Matrix6X J_;
  std::vector<CycleSample> samples_;
  std::vector<unsigned char> have_;
  std::vector<signed char> law_;  // per cycle: the index of its law in laws_ (-1: none noted)
  std::uint64_t overflow_ = 0;
  std::optional<Metrics> metrics_;
  SwitchFigures switches_;
};

}  // namespace

void registerMetrics(ComponentRegistry& registry) {
  registry.add<MetricsRecorder>("metrics", "observer: the run's metrics (the method's JSON) from what the graph did");
}

}  // namespace singularis::robot
