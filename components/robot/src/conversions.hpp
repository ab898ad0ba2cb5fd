// Conversions between the IDL topic types (singularis::msg) and the pure libraries' structs.
// Each conversion exists once, here. All are exact copies of doubles, so a quantity that crosses a
// topic arrives bit for bit as the library computed it. None allocates: the destination's vectors
// must already have the robot's size (the components size them in onConfigure).
#pragma once

#include "singularis/control/controller.hpp"
#include "singularis/control/generator.hpp"
#include "singularis/control/state.hpp"

#include "singularis/msg/JointState.h"
#include "singularis/msg/JointTorqueCommand.h"
#include "singularis/msg/ModelState.h"
#include "singularis/msg/RegionState.h"
#include "singularis/msg/TaskReference.h"

#include <cstdint>

namespace singularis::robot {

// ---- joint vectors ----
template <class Array>
inline void toArray(const VectorX& v, Array& a) {
  for (Eigen::Index i = 0; i < v.size(); ++i) a[static_cast<std::size_t>(i)] = v[i];
}
template <class Array>
inline void fromArray(const Array& a, VectorX& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = a[static_cast<std::size_t>(i)];
}

// ---- ModelState ----
inline void toMsg(const ModelState& s, msg::ModelState& m) {
  const int n = static_cast<int>(s.q.size());
  m.dof(static_cast<std::uint16_t>(n));
  toArray(s.q, m.q());
  toArray(s.qd, m.qd());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.R_WE()[r][c] = s.X_WE.R(r, c);
    m.p_WE_W()[r] = s.X_WE.p[r];
  }
  for (int r = 0; r < 6; ++r) {
    m.twist()[r] = s.twist[r];
    m.Jdot_qd()[r] = s.Jdot_qd[r];
    for (int c = 0; c < n; ++c) m.J()[r][c] = s.J(r, c);
  }
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) m.A()[r][c] = s.A(r, c);
    m.b()[r] = s.b[r];
    m.g()[r] = s.g[r];
    for (int k = 0; k < 3; ++k) {
      m.axis_W()[r][k] = s.axis_W[r][k];
      m.origin_W()[r][k] = s.origin_W[r][k];
    }
  }
  m.observed(s.observed);
  toArray(s.qd_observed, m.qd_observed());
  toArray(s.disturbance, m.disturbance());
}

// `s` must be ModelState(dof).
inline void fromMsg(const msg::ModelState& m, ModelState& s) {
  const int n = static_cast<int>(s.q.size());
  fromArray(m.q(), s.q);
  fromArray(m.qd(), s.qd);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s.X_WE.R(r, c) = m.R_WE()[r][c];
    s.X_WE.p[r] = m.p_WE_W()[r];
  }
  for (int r = 0; r < 6; ++r) {
    s.twist[r] = m.twist()[r];
    s.Jdot_qd[r] = m.Jdot_qd()[r];
    for (int c = 0; c < n; ++c) s.J(r, c) = m.J()[r][c];
  }
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) s.A(r, c) = m.A()[r][c];
    s.b[r] = m.b()[r];
    s.g[r] = m.g()[r];
    for (int k = 0; k < 3; ++k) {
      s.axis_W[r][k] = m.axis_W()[r][k];
      s.origin_W[r][k] = m.origin_W()[r][k];
    }
  }
  s.observed = m.observed();
  fromArray(m.qd_observed(), s.qd_observed);
  fromArray(m.disturbance(), s.disturbance);
}

// ---- RegionState ----
inline const char* regionName(Region::Kind kind) {
  switch (kind) {
    case Region::Kind::Wrist: return "wrist";
    case Region::Kind::Elbow: return "elbow";
    case Region::Kind::Shoulder: return "shoulder";
    case Region::Kind::Generic: break;
  }
  return "svd";
}

inline void toMsg(const RegionState& s, int dof, msg::RegionState& m) {
  m.dof(static_cast<std::uint16_t>(dof));
  m.count(static_cast<std::uint16_t>(s.count));
  for (int i = 0; i < s.count && i < kMaxRegions; ++i) {
    const Region& r = s.regions[static_cast<std::size_t>(i)];
    msg::Region& mr = m.regions()[static_cast<std::size_t>(i)];
    mr.kind(static_cast<std::uint16_t>(r.kind));
    mr.type(static_cast<std::uint16_t>(r.type));
    mr.factor(r.factor);
    mr.threshold(r.threshold);
    mr.active(r.active);
    for (int k = 0; k < 6; ++k) mr.direction()[k] = r.direction[k];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) mr.R_WS()[a][b] = r.R_WS(a, b);
    for (int k = 0; k < dof; ++k) mr.grad()[k] = k < r.grad.size() ? r.grad[k] : 0.0;
    for (int k = 0; k < dof; ++k) mr.null_motion()[k] = k < r.null_motion.size() ? r.null_motion[k] : 0.0;
    for (int k = 0; k < 6; ++k) mr.direction_rate()[k] = r.direction_rate[k];
  }
}

// Each region's grad and null_motion must already have dof entries (see sizeRegionState).
inline void fromMsg(const msg::RegionState& m, RegionState& s) {
  s.count = m.count() < kMaxRegions ? m.count() : kMaxRegions;
  for (int i = 0; i < s.count; ++i) {
    const msg::Region& mr = m.regions()[static_cast<std::size_t>(i)];
    Region& r = s.regions[static_cast<std::size_t>(i)];
    r.kind = static_cast<Region::Kind>(mr.kind());
    r.name = regionName(r.kind);
    r.type = mr.type();
    r.factor = mr.factor();
    r.threshold = mr.threshold();
    r.active = mr.active();
    for (int k = 0; k < 6; ++k) r.direction[k] = mr.direction()[k];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) r.R_WS(a, b) = mr.R_WS()[a][b];
    fromArray(mr.grad(), r.grad);
    fromArray(mr.null_motion(), r.null_motion);
    for (int k = 0; k < 6; ++k) r.direction_rate[k] = mr.direction_rate()[k];
  }
}

inline void sizeRegionState(RegionState& s, int dof) {
  for (Region& r : s.regions) {
    r.grad = VectorX::Zero(dof);
    r.null_motion = VectorX::Zero(dof);
  }
}

// ---- TaskReference ----
inline void toMsg(const TaskReference& r, const GeneratorStatus& gs, msg::TaskReference& m) {
  for (int k = 0; k < 3; ++k) {
    m.p()[k] = r.p[k];
    m.v()[k] = r.v[k];
    m.a()[k] = r.a[k];
    m.w()[k] = r.w[k];
    m.wd()[k] = r.wd[k];
  }
  m.orientation()[0] = r.R.w();
  m.orientation()[1] = r.R.x();
  m.orientation()[2] = r.R.y();
  m.orientation()[3] = r.R.z();
  m.move(static_cast<std::uint16_t>(gs.move));
  m.replans(static_cast<std::uint32_t>(gs.replans));
  m.replanned(gs.replanned);
}

inline void fromMsg(const msg::TaskReference& m, TaskReference& r) {
  for (int k = 0; k < 3; ++k) {
    r.p[k] = m.p()[k];
    r.v[k] = m.v()[k];
    r.a[k] = m.a()[k];
    r.w[k] = m.w()[k];
    r.wd[k] = m.wd()[k];
  }
  r.R.w() = m.orientation()[0];
  r.R.x() = m.orientation()[1];
  r.R.y() = m.orientation()[2];
  r.R.z() = m.orientation()[3];
}

// ---- JointTorqueCommand ----
inline void toMsg(const VectorX& tau, const ControllerStatus& cs, msg::JointTorqueCommand& m) {
  m.dof(static_cast<std::uint16_t>(tau.size()));
  toArray(tau, m.tau());
  m.removed_directions(static_cast<std::uint16_t>(cs.removed_directions));
  m.blend(cs.blend);
  m.exit_damping(cs.exit_damping);
  m.held(cs.held);
  m.clamped(static_cast<std::uint16_t>(cs.clamped));
  for (int k = 0; k < 6; ++k) m.error()[k] = cs.error[k];
}

// The re-planning a law asks of the trajectory, on the command (ReplanPolicy).
inline void toMsg(const ReplanConfig& c, msg::ReplanPolicy& m) {
  m.enabled(c.enabled);
  m.from_desired(c.anchor == ReplanConfig::Anchor::SingularDirection);
  m.only_when_ahead(c.only_when_ahead);
  m.min_duration(c.min_duration);
  m.max_speed(c.max_speed);
}
inline void fromMsg(const msg::ReplanPolicy& m, ReplanConfig& c) {
  c.enabled = m.enabled();
  c.anchor = m.from_desired() ? ReplanConfig::Anchor::SingularDirection : ReplanConfig::Anchor::Measured;
  c.only_when_ahead = m.only_when_ahead();
  c.min_duration = m.min_duration();
  c.max_speed = m.max_speed();
}

}  // namespace singularis::robot
