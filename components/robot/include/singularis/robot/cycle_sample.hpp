// One cycle of a run as the metrics see it (singularis::CycleSample), from the messages of that
// cycle: the plant's true joint state, the command applied, the reference and the regions. Shared
// by the `metrics` component (live) and `singularis analyze` (from a recording), so that both give
// the same numbers as `singularis sim`'s loop (components/sim/src/simulation.cpp) by construction.
#pragma once

#include "singularis/control/metrics.hpp"
#include "singularis/model/dynamics.hpp"
#include "singularis/model/model.hpp"
#include "singularis/msg/JointState.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/RegionState.h"
#include "singularis/msg/TaskReference.h"

#include <vector>

namespace singularis::robot {

// Fills `s` (whose vectors are already sized to the model's dof: no allocation). `J` is a
// preallocated 6 x dof work matrix. Returns false if a message has the wrong number of joints.
inline bool fillCycleSample(const Model& model, Data& data, int frame, const Vector3d& offset, double t,
                            const msg::JointState& truth, const msg::JointTorqueCommand& cmd,
                            const msg::TaskReference& ref, const msg::RegionState& regions, Matrix6X& J,
                            CycleSample& s) {
  const int n = model.dof();
  if (truth.dof() != n || cmd.dof() != n) return false;
  s.t = t;
  for (int i = 0; i < n; ++i) {
    s.q[i] = truth.q()[static_cast<std::size_t>(i)];
    s.qd[i] = truth.qd()[static_cast<std::size_t>(i)];
    s.tau[i] = cmd.tau()[static_cast<std::size_t>(i)];
  }
  const Pose X_WF = framePose(model, data, s.q, frame);
  s.p = X_WF * offset;
  s.R = Eigen::Quaterniond(X_WF.R);
  pointJacobian(model, data, s.q, frame, offset, J);
  s.v = (J * s.qd).head<3>();
  for (int k = 0; k < 3; ++k) s.p_d[k] = ref.p()[static_cast<std::size_t>(k)];
  s.R_d = Eigen::Quaterniond(ref.orientation()[0], ref.orientation()[1], ref.orientation()[2], ref.orientation()[3]);
  for (int i = 0; i < kMaxRecordedRegions; ++i) {
    const bool used = i < regions.count();
    s.factor[i] = used ? regions.regions()[static_cast<std::size_t>(i)].factor() : 0.0;
    s.inside[i] = used && regions.regions()[static_cast<std::size_t>(i)].active();
  }
  s.replanned = ref.replanned();
  s.switched = false;  // the caller marks a change of law (it knows the cycle before's)
  return true;
}

// Cycles that never completed (have[k] == 0; realtime: a sample lost or a command that never
// came) are interpolated linearly between their recorded neighbours, so that the samples stay
// uniformly spaced and add no artificial jerk; a gap at the start repeats the first recorded one.
// `samples` holds the cycles 0 .. samples.size() - 1. Returns the number of gaps filled.
inline std::size_t fillGaps(std::vector<CycleSample>& samples, const std::vector<unsigned char>& have, double dt) {
  const std::size_t last = samples.size();
  std::size_t gaps = 0;
  std::size_t prev = last;  // the last recorded cycle before k (last: none yet)
  for (std::size_t k = 0; k < last; ++k) {
    if (have[k]) {
      prev = k;
      continue;
    }
    ++gaps;
    std::size_t next = k + 1;
    while (next < last && !have[next]) ++next;
    if (next == last && prev == last) break;  // nothing recorded at all
    const CycleSample b = next < last ? samples[next] : samples[prev];
    const CycleSample a = prev < last ? samples[prev] : b;
    const double w = prev < last && next < last ? static_cast<double>(k - prev) / static_cast<double>(next - prev) : 0.0;
    CycleSample& s = samples[k];
    s = a;
    s.t = static_cast<double>(k) * dt;
    s.q = (1 - w) * a.q + w * b.q;
    s.qd = (1 - w) * a.qd + w * b.qd;
    s.tau = (1 - w) * a.tau + w * b.tau;
    s.p = (1 - w) * a.p + w * b.p;
    s.p_d = (1 - w) * a.p_d + w * b.p_d;
    s.v = (1 - w) * a.v + w * b.v;
    s.R = a.R.slerp(w, b.R);
    s.R_d = a.R_d.slerp(w, b.R_d);
    for (int i = 0; i < kMaxRecordedRegions; ++i) s.factor[i] = (1 - w) * a.factor[i] + w * b.factor[i];
    s.replanned = false;  // an event is not copied into the cycles around it
    s.switched = false;
  }
  return gaps;
}

// Marks samples[k].switched where the law that commanded cycle k (law[k], an index into the run's
// laws; < 0: not known) differs from the law of the last recorded cycle before it.
inline void markSwitches(std::vector<CycleSample>& samples, const std::vector<unsigned char>& have,
                         const std::vector<signed char>& law) {
  int last = -1;
  for (std::size_t k = 0; k < samples.size() && k < have.size() && k < law.size(); ++k) {
    if (!have[k] || law[k] < 0) continue;
    samples[k].switched = last >= 0 && law[k] != last;
    last = law[k];
  }
}

}  // namespace singularis::robot
