#include "singularis/control/generator.hpp"

#include <algorithm>
#include <cmath>

namespace singularis {

ReplanConfig replanConfigFor(const ControllerConfig& cc) {
  const RegionHandling h = cc.handling ? *cc.handling : handlingFor(cc.law);
  ReplanConfig cfg;
  cfg.enabled = cc.law == ControlLaw::Paper || cc.law == ControlLaw::Blend;
  if (h.anchored_replan) cfg.anchor = ReplanConfig::Anchor::SingularDirection;
  // The paper re-plans for its Case 2 (the arm leaves ahead of the trajectory); its Case 1 (behind)
  // is cured by the controller's exit damping (§4.2's reading). The anchored re-plan serves both, and
  // so does the paper's §3.2.1 reading (paper-replan: a new trajectory at every type-1 exit).
  cfg.only_when_ahead = h.exit_damping && !h.anchored_replan && !h.replan_behind;
  return cfg;
}

ReplanConfig replanConfigFor(ControlLaw law) {
  ControllerConfig cc;
  cc.law = law;
  return replanConfigFor(cc);
}

bool exitsAhead(const ModelState& ms, const TaskReference& ref, const Region& r) {
  Vector3d u = r.direction.head<3>();
  const double n = u.norm();
  if (n < 1e-9) return true;
  u /= n;
  // Ahead: along u the desired point lies behind the arm, in the direction it is moving.
  return u.dot(ref.p - ms.X_WE.p) * u.dot(ms.twist.head<3>()) < 0.0;
}

void TrajectoryGenerator::start(double t0, const Pose& X_WE0, const std::vector<Move>& moves) {
  moves_ = moves;
  move_ = 0;
  replans_ = 0;
  was_active_.fill(false);
  entered_at_.fill(t0);
  TaskReference from;
  from.p = X_WE0.p;
  from.R = Eigen::Quaterniond(X_WE0.R);
  if (moves_.empty()) {
    traj_ = TaskTrajectory::fromRest(t0, 1e-3, from.p, from.R, from.p, from.R);
    return;
  }
  beginMove(t0, from, true);
}

void TrajectoryGenerator::beginMove(double t, const TaskReference& from, bool from_rest) {
  const Move& m = moves_[move_];
  move_start_ = t;
  m_duration_planned_ = m.duration;
  traj_ = from_rest ? TaskTrajectory::fromRest(t, m.duration, from.p, from.R, m.position, m.orientation)
                    : TaskTrajectory::fromState(t, m.duration, from, m.position, m.orientation);
}

double TrajectoryGenerator::boundedDuration(double wanted, const Vector3d& from, const Vector3d& to) const {
  const double d = (to - from).norm();
  return std::max({wanted, cfg_.min_duration, cfg_.max_speed > 0.0 ? 1.875 * d / cfg_.max_speed : 0.0});
}

double TrajectoryGenerator::plannedEnd() const {
  double end = traj_.endTime();
  for (size_t k = static_cast<size_t>(move_) + 1; k < moves_.size(); ++k) end += moves_[k].duration;
  return end;
}

void TrajectoryGenerator::restartFrom(double t, const ModelState& ms) {
  if (moves_.empty()) return;
  TaskReference from;
  from.p = ms.X_WE.p;
  from.R = Eigen::Quaterniond(ms.X_WE.R);
  from.v = ms.twist.head<3>();
  from.w = ms.twist.tail<3>();
  const int k = std::min<int>(move_, static_cast<int>(moves_.size()) - 1);
  const double left = std::max(0.0, traj_.endTime() - t);
  traj_ = TaskTrajectory::fromState(t, boundedDuration(left, from.p, moves_[k].position), from, moves_[k].position,
                                    moves_[k].orientation);
}

void TrajectoryGenerator::update(double t, const ModelState& ms, const RegionState& rs, TaskReference& out,
                                 GeneratorStatus& status) {
  status.replanned = false;
  // Next move when the current one has ended.
  while (move_ + 1 < static_cast<int>(moves_.size()) && t >= traj_.endTime()) {
    const TaskReference end = traj_.at(traj_.endTime());
    ++move_;
    beginMove(traj_.endTime(), end, true);
  }
  for (int i = 0; i < rs.count; ++i) {
    const Region& r = rs.regions[i];
    if (r.active && !was_active_[i]) entered_at_[i] = t;
    if (!r.active && was_active_[i] && r.type == 1 && cfg_.enabled && !moves_.empty() &&
        (!cfg_.only_when_ahead || exitsAhead(ms, traj_.at(t), r))) {
      const double inside = t - std::max(entered_at_[i], move_start_);
      // The paper's duration, T − (time inside), assumes the move starts at the region; in general
      // it is the time left until the move's original end.
      const double left = move_start_ + m_duration_planned_ - t;
      const Move& m = moves_[move_];
      TaskReference from;
      if (cfg_.anchor == ReplanConfig::Anchor::SingularDirection) {
        // The desired state now, moved along the singular direction u onto the measured one.
        from = traj_.at(t);
        Vector6 x_err, v_err;
        x_err << ms.X_WE.p - from.p, quaternionLog(Eigen::Quaterniond(ms.X_WE.R) * from.R.conjugate());
        v_err << ms.twist.head<3>() - from.v, ms.twist.tail<3>() - from.w;
        const Vector6 dx = r.direction.dot(x_err) * r.direction, dv = r.direction.dot(v_err) * r.direction;
        from.p += dx.head<3>();
        from.R = (quaternionExp(dx.tail<3>()) * from.R).normalized();
        from.v += dv.head<3>();
        from.w += dv.tail<3>();
      } else {
        from.p = ms.X_WE.p;
        from.R = Eigen::Quaterniond(ms.X_WE.R);
        from.v = ms.twist.head<3>();
        from.w = ms.twist.tail<3>();
      }
      const double T = boundedDuration(left, from.p, m.position);
      traj_ = TaskTrajectory::fromState(t, T, from, m.position, m.orientation);
      ++replans_;
      status.replanned = true;
      status.inside_time = inside;
    }
    was_active_[i] = r.active;
  }
  out = traj_.at(t);
  status.move = (move_ + 1 == static_cast<int>(moves_.size()) && t >= traj_.endTime()) ? static_cast<int>(moves_.size())
                                                                                          : move_;
  status.replans = replans_;
}

}  // namespace singularis
