// Kinematics, dynamics and operational-space quantities of a serial chain, as free functions of an
// immutable Model and a preallocated Data (the Pinocchio split).
//
// Nothing here allocates after Data's constructor: every buffer has a compile-time maximum size.
// Results are tagged with the q (and qd) they were computed at; a function that needs forward
// kinematics takes q and recomputes it if Data holds another configuration, so a stale pose or
// Jacobian cannot be used by mistake.
//
// Jacobians are geometric, in the base (world) frame W, rows [v; w]: the linear velocity of the
// point and the angular velocity of its body.
#pragma once

#include "singularis/model/model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <array>

namespace singularis {

struct Data {
  explicit Data(const Model& model);

  int nv = 0;

  // Forward kinematics, valid for kin_q.
  bool kin_valid = false;
  VectorX kin_q;
  std::array<Pose, kMaxDof> X_PB;  // body i in its parent body (joint rotation included)
  std::array<Pose, kMaxDof> X_WB;  // body i in the base frame W

  // Recursive Newton-Euler scratch, body frames.
  std::array<Vector3d, kMaxDof> w, wd, vd, f, n;

  // Composite-rigid-body scratch, subtree of body i: mass, first moment and rotational inertia
  // about the world origin, W frame.
  std::array<double, kMaxDof> mc;
  std::array<Vector3d, kMaxDof> hc;
  std::array<Matrix3d, kMaxDof> Ic;

  // Joint-space dynamics, valid for dyn_q (and dyn_qd for b).
  bool dyn_valid = false;
  VectorX dyn_q, dyn_qd;
  MatrixX A;                 // mass matrix, armature included
  Eigen::LLT<MatrixX> A_llt; // its Cholesky factor
  VectorX b;                 // Coriolis and centrifugal torques b(q, qd)
  VectorX g;                 // gravity torques g(q): the torque that holds the arm still
  VectorX tau_tmp;           // scratch

  // Operational-space quantities of one point (see updateOperationalSpace).
  Matrix6X J;          // geometric Jacobian of the point, W frame, rows [v; w]
  Vector6 Jdot_qd;     // J̇ q̇, W frame
  Matrix6 Lambda_inv;  // J A⁻¹ Jᵀ
  Matrix6 Lambda;      // (J A⁻¹ Jᵀ)⁻¹
  Eigen::LDLT<Matrix6> Lambda_inv_ldlt;
  MatrixX6 Ainv_Jt;    // A⁻¹ Jᵀ
  MatrixX6 Jbar;       // dynamically consistent inverse A⁻¹ Jᵀ Λ
  MatrixX N;           // null-space projector I − J̄ J
  Vector6 mu;          // J̄ᵀ b − Λ J̇ q̇
  Vector6 p;           // J̄ᵀ g
};

// Forward kinematics of every body for q (no-op if Data already holds q).
void forwardKinematics(const Model& model, Data& data, const VectorX& q);

// Pose of a frame (any URDF link) in W at q.
Pose framePose(const Model& model, Data& data, const VectorX& q, int frame);

// Geometric Jacobian of the point p_F (expressed in frame F) rigidly attached to frame F.
void pointJacobian(const Model& model, Data& data, const VectorX& q, int frame, const Vector3d& p_F,
                   Matrix6X& J);

// J̇ q̇ of the same point: its classical linear acceleration and the angular acceleration of its
// body when q̈ = 0, in W.
Vector6 pointJdotQdot(const Model& model, Data& data, const VectorX& q, const VectorX& qd, int frame,
                      const Vector3d& p_F);

// Joint-space mass matrix with rotor armature (composite rigid body algorithm) into data.A.
void massMatrix(const Model& model, Data& data, const VectorX& q);

// Inverse dynamics A(q) q̈ + b(q, q̇) + g(q), recursive Newton-Euler with armature, no friction.
// with_gravity = false drops g(q).
void inverseDynamics(const Model& model, Data& data, const VectorX& q, const VectorX& qd,
                     const VectorX& qdd, VectorX& tau, bool with_gravity = true);

// b(q, q̇) and g(q) into data.b, data.g (two Newton-Euler passes).
void nonlinearEffects(const Model& model, Data& data, const VectorX& q, const VectorX& qd);

// Torque that friction exerts at q̇ (toolbox form, joint side):
//   tau_f = -|G| (B |G| q̇ + Tc(sign q̇)),   Tc = Tc+ for q̇ > 0, Tc- for q̇ < 0, 0 at rest.
void frictionTorque(const Model& model, const VectorX& qd, VectorX& tau_f);

// q̈ = A⁻¹ (τ + τ_f − b − g); friction term only if with_friction.
void forwardDynamics(const Model& model, Data& data, const VectorX& q, const VectorX& qd,
                     const VectorX& tau, VectorX& qdd, bool with_friction = false);

// Λ = (J A⁻¹ Jᵀ)⁻¹ of the point p_F on frame F at q, with J, A (and its Cholesky factor),
// Λ⁻¹ and A⁻¹Jᵀ, into data. Returns false if J A⁻¹ Jᵀ is singular to working precision.
bool operationalSpaceInertia(const Model& model, Data& data, const VectorX& q, int frame,
                             const Vector3d& p_F = Vector3d::Zero());

// Everything one operational-space cycle needs, for the point p_F on frame F, at (q, q̇):
// kinematics, J, J̇q̇, A (and its Cholesky factor), b, g, Λ, J̄, N, μ, p.
// Returns false (and leaves Λ as the pseudo-inverse-free LDLT result) if J A⁻¹ Jᵀ is singular
// to working precision; callers near a singularity use the reduced quantities instead.
bool updateOperationalSpace(const Model& model, Data& data, const VectorX& q, const VectorX& qd,
                            int frame, const Vector3d& p_F = Vector3d::Zero());

// Kinetic and potential energy (potential zero at the base origin height), armature included.
double kineticEnergy(const Model& model, Data& data, const VectorX& q, const VectorX& qd);
double potentialEnergy(const Model& model, Data& data, const VectorX& q);

// Checks a joint vector's size against the model; throws std::invalid_argument with expected and
// actual sizes. Not for use inside a control cycle (it builds a message).
void checkJointVector(const Model& model, const VectorX& v, const char* what);

}  // namespace singularis
