// What a scenario's desired path asks of the arm, measured without any controller. The path (the
// moves' quintics, sampled evenly in time) is followed by damped-least-squares inverse kinematics
// in two halves that meet at its closest approach to a singular region:
//   forward  from the start configuration q0 up to the closest approach;
//   backward from the goal configuration (solved from q0 directly: the branch the arm is on, which
//            is where a singularity-handling law takes it) down to the closest approach.
// Exact IK through a near-singular point can change branch (at the PUMA's wrist it flips joints 4
// and 6 by about π on a sideways path, where every handling law crosses with q5 changing sign);
// the two halves keep to the configurations every law must pass through away from the region.
// Along both we measure the reach (the IK residual), the joint-limit margin and the factors of
// the scenario's region detector.
//
// Used by the scenario families (families.hpp) to check every generated path instead of assuming
// it is valid. Not real-time (allocates).
#pragma once

#include "singularis/control/scenario.hpp"

#include <functional>
#include <string>
#include <vector>

namespace singularis {

struct PathCheckConfig {
  int samples = 500;              // points of the desired path (the moves' quintics), evenly in time
  int iterations = 40;            // IK iterations per point at most
  double dls_epsilon = 0.04;      // σmin of J below which the IK is damped, λ² = λ²max (1 − (σ/ε)²)
  double dls_lambda_max2 = 4e-4;  // λ²max
};

struct PathMeasure {
  // IK residual along the path: the largest position error (m) and orientation error (rad) left
  // after the iterations at a point, over the points outside every region (inside one the damped
  // IK leaves an error along the singular direction by design) and over all; at the goal (solved
  // from q0) separately.
  double max_position_residual = 0.0, max_orientation_residual = 0.0;
  double max_position_residual_all = 0.0;
  double goal_position_residual = 0.0, goal_orientation_residual = 0.0;
  // The smallest distance of any joint from its limits along the path, rad, and the joint (1-based).
  double min_limit_margin = 0.0;
  int limit_joint = 0;
  // Per region of the scenario's detector (names as the detector gives them): the smallest
  // |factor| / threshold along the path and when (s since the start); whether the start is inside.
  struct Region {
    std::string name;
    double min_ratio = 0.0;
    double t_min = 0.0;
    bool start_inside = false;
  };
  std::vector<Region> regions;
  // The smallest |named(q)| along the path for a caller's factor (see measurePath's `named`).
  double min_named = 0.0;
  double t_closest = 0.0;  // where the halves meet, s
  VectorX q_goal;          // the goal configuration
};

// `region`: the detector's region whose closest approach splits the path (empty: the closest
// approach to any region). `named`: an extra singular factor of q to track (e.g. the UR5e's
// analytic shoulder factor), or empty.
PathMeasure measurePath(const Scenario& sc, const std::string& region = "", const PathCheckConfig& cfg = {},
                        const std::function<double(const Model&, const VectorX&)>& named = {});

// Damped-least-squares IK of the scenario's controlled point to a pose from q (updated in place);
// returns the position and orientation residual (m, rad).
std::pair<double, double> solvePose(const Model& model, int frame, const Vector3d& offset, const Vector3d& p,
                                    const Eigen::Quaterniond& R, VectorX& q, const PathCheckConfig& cfg = {},
                                    int iterations = -1);

}  // namespace singularis
