// The trajectory generator and exit re-planner (Oetomo & Ang §3.2.1).
//
// Runs a list of point-to-point moves one after the other. With re-planning on, when the arm
// leaves a type-1 region during a move, a new trajectory is planned from the current position and
// velocity to the move's goal. Its duration is the time left until the move's original end: for a
// move that starts inside the region (the paper's case) that is exactly the paper's "original
// duration minus the time spent inside"; for a region met mid-move it keeps the original end time
// instead of stretching the move. Never less than the lower bound max(min_duration,
// 1.875 d / max_speed), d the distance left (1.875 d / T is the peak speed of a rest-to-rest quintic
// over d), so a late exit does not ask for more than max_speed.
#pragma once

#include "singularis/control/controller.hpp"
#include "singularis/control/state.hpp"
#include "singularis/control/trajectory.hpp"

#include <vector>

namespace singularis {

struct Move {
  Vector3d position = Vector3d::Zero();          // goal of the controlled point, W, m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double duration = 1.0;                         // s
};

struct ReplanConfig {
  bool enabled = false;
  // Where the re-planned trajectory starts. Measured: the measured position and velocity (the
  // paper). Singular direction (ours): the current desired state with only its component along
  // the singular direction replaced by the measured one, and the desired acceleration kept, so
  // the tracking error is continuous across the re-plan in every direction.
  enum class Anchor { Measured, SingularDirection };
  Anchor anchor = Anchor::Measured;
  // Re-plan only when the arm leaves ahead of the desired point along the singular direction (the
  // paper's Case 2); when it leaves behind (Case 1) the controller's exit damping takes the error.
  bool only_when_ahead = false;
  double min_duration = 0.3;  // s
  double max_speed = 0.5;     // m/s
};

// The re-planning each law uses, defined once: paper re-plans from the measured state, blend
// (ours) from the desired state moved along the singular direction; the others do not re-plan.
ReplanConfig replanConfigFor(ControlLaw law);
// The same for a configuration with its region handling (the ablation variants).
ReplanConfig replanConfigFor(const ControllerConfig& cfg);

// The paper's Case 2 at a type-1 exit: the arm is ahead of the desired point along the region's
// singular direction (in the direction it moves); false for Case 1 (behind).
bool exitsAhead(const ModelState& ms, const TaskReference& ref, const Region& r);

struct GeneratorStatus {
  int move = 0;          // index of the move in progress (== moves.size() when all are done)
  int replans = 0;       // re-plans so far
  bool replanned = false;  // a re-plan happened this cycle
  double inside_time = 0.0;  // time spent inside the last exited type-1 region, s
};

class TrajectoryGenerator {
 public:
  explicit TrajectoryGenerator(const ReplanConfig& cfg = {}) : cfg_(cfg) {}

  // Not real-time (copies the moves). The first move starts at t0 from the given pose, at rest.
  void start(double t0, const Pose& X_WE0, const std::vector<Move>& moves);
  // Real-time: no allocation. Re-plans on a type-1 exit (if enabled) from the measured state.
  void update(double t, const ModelState& ms, const RegionState& rs, TaskReference& out, GeneratorStatus& status);
  // The re-planning from now on (the trajectory follows the active controller's). Real-time.
  void setReplan(const ReplanConfig& cfg) noexcept { cfg_ = cfg; }
  const ReplanConfig& replan() const noexcept { return cfg_; }
  // Bumpless take-over (controller switch): restart the current move from the measured state.
  void restartFrom(double t, const ModelState& ms);

  const TaskTrajectory& current() const { return traj_; }
  const std::vector<Move>& moves() const { return moves_; }
  // End time of the last move as planned now (re-planning may move it).
  double plannedEnd() const;

 private:
  void beginMove(double t, const TaskReference& from, bool from_rest);
  double boundedDuration(double wanted, const Vector3d& from, const Vector3d& to) const;

  ReplanConfig cfg_;
  std::vector<Move> moves_;
  TaskTrajectory traj_;
  int move_ = 0;
  double move_start_ = 0.0;
  double m_duration_planned_ = 0.0;  // the move's original duration (re-plans keep its end time)
  int replans_ = 0;
  std::array<bool, kMaxRegions> was_active_{};
  std::array<double, kMaxRegions> entered_at_{};
};

}  // namespace singularis
