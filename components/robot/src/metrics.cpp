// metrics: true joint state + command + reference + regions in -> the run's metrics JSON.
//
// The observer of a deployment: for every cycle k it records what `singularis sim` records (the
// true q and q̇ from the plant's `truth` output, the commanded τ, the reference, the region
// factors and activity the controllers saw) into storage sized at configure time, and when the
// deployment stops it computes the metrics of the method (components/control/metrics.hpp) and
// writes them to `file` (`singularis deploy --metrics FILE` sets it). Nothing is allocated, locked
// or printed per cycle.
//
// A cycle that never completed (realtime: a sample lost or a command that never came) is
// interpolated between its neighbours, so that the samples stay uniformly spaced, and counted
// (`gaps` in the log line at the end). In lockstep there are none (lossless observer inputs).
#include "common.hpp"
#include "conversions.hpp"

#include "singularis/control/metrics.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/sim/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

namespace singularis::robot {
namespace {
using namespace framework;

class MetricsRecorder final : public Component {
 public:
  MetricsRecorder() {
    declareInput(truth_in_, "truth", "true joint state (the plant's `truth` output)", PortOptions::losslessInput(64));
    declareInput(cmd_in_, "cmd", "the torque command applied in the cycle", PortOptions::losslessInput(64));
    declareInput(ref_in_, "ref", "task reference", PortOptions::losslessInput(64));
    declareInput(regions_in_, "regions", "singular regions", PortOptions::losslessInput(64));
    declareParameter(scenario_, "scenario", std::string("wrist-crossing"),
                     "scenario (name or path): robot, controlled point, goal, duration");
    declareParameter(law_, "law", "paper", controlLawNames(), "the controller's name in the metrics");
    declareParameter(file_, "file", std::string(), "where the metrics JSON is written at the end (empty: nowhere)");
  }

  const std::optional<Metrics>& metrics() const { return metrics_; }

  void onConfigure() override {
    scenario_value_ = loadScenario(context().resolvePath(*scenario_));
    const Scenario& sc = scenario_value_;
    model_.emplace(buildModelFromUrdfFile(sc.urdf));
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
    q_ = VectorX::Zero(n);
    metrics_.reset();
  }

  void onActivate() override {
    std::fill(have_.begin(), have_.end(), 0);
    overflow_ = 0;
    metrics_.reset();
  }

  UpdateCode update(const CycleInfo& cycle) noexcept override {
    if (cycle.cycle >= samples_.size()) {
      ++overflow_;
      return UpdateCode::kOk;
    }
    const msg::JointState& js = truth_in_.get();
    const msg::JointTorqueCommand& c = cmd_in_.get();
    const int n = model_->dof();
    if (js.dof() != n || c.dof() != n) return UpdateCode::kError;
    CycleSample& s = samples_[cycle.cycle];
    s.t = static_cast<double>(cycle.cycle) * scenario_value_.dt;
    fromArray(js.q(), s.q);
    fromArray(js.qd(), s.qd);
    fromArray(c.tau(), s.tau);
    const Pose X_WF = framePose(*model_, *data_, s.q, frame_);
    s.p = X_WF * scenario_value_.offset;
    s.R = Eigen::Quaterniond(X_WF.R);
    pointJacobian(*model_, *data_, s.q, frame_, scenario_value_.offset, J_);
    s.v = (J_ * s.qd).head<3>();
    const msg::TaskReference& r = ref_in_.get();
    for (int k = 0; k < 3; ++k) s.p_d[k] = r.p()[k];
    s.R_d = Eigen::Quaterniond(r.orientation()[0], r.orientation()[1], r.orientation()[2], r.orientation()[3]);
    const msg::RegionState& rs = regions_in_.get();
    for (int i = 0; i < kMaxRecordedRegions; ++i) {
      const bool used = i < rs.count();
      s.factor[i] = used ? rs.regions()[i].factor() : 0.0;
      s.inside[i] = used && rs.regions()[i].active();
    }
    have_[cycle.cycle] = 1;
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
    // Gaps (cycles that never completed) are interpolated linearly between their recorded
    // neighbours, so that they add no artificial jerk; a gap at the start repeats the first one.
    std::size_t gaps = 0;
    std::size_t prev = last;  // the last recorded cycle before k (last: none yet)
    for (std::size_t k = 0; k < last; ++k) {
      if (have_[k]) {
        prev = k;
        continue;
      }
      ++gaps;
      std::size_t next = k + 1;
      while (next < last && !have_[next]) ++next;
      const CycleSample& b = samples_[next];
      const CycleSample& a = prev < last ? samples_[prev] : b;
      const double w = prev < last ? static_cast<double>(k - prev) / static_cast<double>(next - prev) : 0.0;
      CycleSample& s = samples[k];
      s = a;
      s.t = static_cast<double>(k) * scenario_value_.dt;
      s.q = (1 - w) * a.q + w * b.q;
      s.qd = (1 - w) * a.qd + w * b.qd;
      s.tau = (1 - w) * a.tau + w * b.tau;
      s.p = (1 - w) * a.p + w * b.p;
      s.p_d = (1 - w) * a.p_d + w * b.p_d;
      s.v = (1 - w) * a.v + w * b.v;
      s.R = a.R.slerp(w, b.R);
      s.R_d = a.R_d.slerp(w, b.R_d);
      for (int i = 0; i < kMaxRecordedRegions; ++i) s.factor[i] = (1 - w) * a.factor[i] + w * b.factor[i];
    }
    metrics_ = computeMetrics(metricsInputFor(scenario_value_, *model_, law_.value(), samples));
    if (gaps > 0 || last < samples_.size())
      std::cerr << "singularis: metrics '" << context().name << "': " << recorded << " of " << samples_.size()
                << " cycles recorded, " << gaps << " gaps filled, " << overflow_ << " past the scenario's end\n";
    if (file_->empty()) return;
    const std::string tmp = *file_ + ".tmp";
    {
      std::ofstream out(tmp);
      out << metricsToJson(*metrics_) << "\n";
      if (!out) throw std::runtime_error("cannot write the metrics to '" + *file_ + "'");
    }
    if (std::rename(tmp.c_str(), file_->c_str()) != 0)
      throw std::runtime_error("cannot write the metrics to '" + *file_ + "'");
  }

 private:
  Input<msg::JointState> truth_in_;
  Input<msg::JointTorqueCommand> cmd_in_;
  Input<msg::TaskReference> ref_in_;
  Input<msg::RegionState> regions_in_;
  Parameter<std::string> scenario_, file_;
  EnumParameter law_;
  Scenario scenario_value_;
  std::optional<Model> model_;
  std::optional<Data> data_;
  int frame_ = 0;
  Matrix6X J_;
  VectorX q_;
  std::vector<CycleSample> samples_;
  std::vector<unsigned char> have_;
  std::uint64_t overflow_ = 0;
  std::optional<Metrics> metrics_;
};

}  // namespace

void registerMetrics(ComponentRegistry& registry) {
  registry.add<MetricsRecorder>("metrics", "observer: the run's metrics (the method's JSON) from what the graph did");
}

}  // namespace singularis::robot
