// The quantities the control components exchange each cycle, as plain fixed-size structs: the pure
// library's mirror of the IDL topics (model state, region state, task reference).
#pragma once

#include "singularis/control/trajectory.hpp"
#include "singularis/model/dynamics.hpp"

#include <array>

namespace singularis {

// What the kinematics component computes for the others at (q, q̇), for one controlled point E.
struct ModelState {
  VectorX q, qd;                   // rad, rad/s
  Pose X_WE;                       // pose of the controlled point in W
  Vector6 twist = Vector6::Zero(); // [v; w] of E in W (= J q̇)
  Matrix6X J;                      // geometric Jacobian of E, W frame, rows [v; w]
  Vector6 Jdot_qd = Vector6::Zero();
  MatrixX A;                       // joint-space inertia (armature included)
  VectorX b, g;                    // Coriolis/centrifugal and gravity torques, N m
  std::array<Vector3d, kMaxDof> axis_W;    // joint axes in W
  std::array<Vector3d, kMaxDof> origin_W;  // joint frame origins in W, m
  // The arm's joint observer (joint_observer.hpp: run in the joint-state path on the measured angles
  // and the torque the drives applied; not by computeModelState): its joint rate, rad/s, and its
  // estimate of the joint disturbance torque, N m (the friction beyond the viscous model, unmodelled
  // loads; the controllers subtract it). `observed` is false where no observer ran.
  VectorX qd_observed, disturbance;
  bool observed = false;

  ModelState() = default;
  explicit ModelState(int n);
};

// Fills a ModelState for the point p_F on frame `frame` (data is the caller's scratch).
void computeModelState(const Model& model, Data& data, const VectorX& q, const VectorX& qd, int frame,
                       const Vector3d& p_F, ModelState& out);

inline constexpr int kMaxRegions = 4;

// One singular region D = {q : |s(q)| <= s0} (Oetomo & Ang, eq. 1) and what the controllers need
// of it. The direction is a unit task-space vector [v; w] in W: the component of motion that the
// arm cannot produce at the singularity, i.e. the row removed in the singular frame {S}.
struct Region {
  enum class Kind { Wrist, Elbow, Shoulder, Generic };
  Kind kind = Kind::Generic;
  const char* name = "";           // "wrist", "elbow", "shoulder", "svd"
  int type = 1;                    // 1: null motion moves E along the singular direction; 2: internal only
  double factor = 0.0;             // s(q)
  double threshold = 0.0;          // s0
  bool active = false;             // |s| <= s0 (with the optional hysteresis)
  Vector6 direction = Vector6::Zero();
  Matrix3d R_WS = Matrix3d::Identity();  // singular frame {S}: its x axis along the direction
  VectorX grad;                    // ∂s/∂q (zero where not known)
  // The generic (SVD) model's type-2 null motion: the joint direction that moves nothing of the
  // reduced task (the right singular vector v of σmin) and the rate at which the singular direction
  // turns along it, du/ds (s: the coordinate along v). Zero for the PUMA model's regions, whose
  // type-2 motion is analytic (joint 4).
  VectorX null_motion;
  Vector6 direction_rate = Vector6::Zero();
};

struct RegionState {
  int count = 0;
  std::array<Region, kMaxRegions> regions;
  bool anyActive() const {
    for (int i = 0; i < count; ++i)
      if (regions[i].active) return true;
    return false;
  }
};

}  // namespace singularis
