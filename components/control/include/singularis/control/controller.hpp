// Operational-space torque control (Khatib 1987) with the singularity handling of Oetomo & Ang
// and its baselines, selectable by name:
//
//   osc           full Jacobian, no handling.
//   dls           damped least squares on Λ⁻¹ = J A⁻¹ Jᵀ: Λ = (Λ⁻¹ + λ² I)⁻¹ with Chiaverini's adaptive
//                 damping λ² = (1 − (σ/ε)²) λ²max when the smallest eigenvalue σ of Λ⁻¹ is below ε.
//   reduced       inside a singular region the degenerate direction is removed in the singular
//                 frame (paper §2.2); only joint damping in the null space.
//   reduced-null  plus null-space motion (§2.3): type 1 drives |s| to s0, type 2 turns joint 4 so
//                 that the singular direction is orthogonal to the desired motion.
//   paper         plus exit handling (§3.2): re-planning at a type-1 exit (done by the trajectory
//                 generator, see replanConfigFor) and damping of the disturbance at a type-2 exit.
//   blend         ours: as paper, but the degenerate direction is faded out continuously over a
//                 band s0 (1 − w) ≤ |s| ≤ s0 inside the region (as Stanford's SAI blends full and
//                 reduced laws between singular-value thresholds), so no torque step at entry or
//                 exit: Γ = (1 − α) Γ_full + α Γ_reduced, α a quintic smoothstep of |s| over the band.
//
// All laws share the same gains, so comparisons are fair. The law, written once for all:
//   F* = ẍ_d + Kv ė + Kp e                       (e: position error, orientation error from quaternions)
//   Γ  = Jrᵀ Λr (P (F* − J̇q̇) − Jr q̈0) + A q̈0 + b + g
// which equals Khatib's Γ = Jrᵀ F + Nrᵀ Γ0 with F = Λr P F* + μr + pr, Γ0 = A q̈0 + b + g,
// Nr = I − J̄r Jr, J̄r = A⁻¹ Jrᵀ Λr; P selects the rows kept in the singular frame (P = I outside
// every region, Jr = P J, Λr = (P Λ⁻¹ Pᵀ)⁻¹), and q̈0 = −∇V0 − Kn q̇ is the null-space acceleration.
// The rate of change of P (the singular frame turns with q) is neglected in J̇r q̇ ≈ P J̇ q̇.
#pragma once

#include "singularis/control/friction.hpp"
#include "singularis/control/state.hpp"

#include <Eigen/QR>

#include <optional>
#include <string>
#include <vector>

namespace singularis {

enum class ControlLaw { Osc, Dls, Reduced, ReducedNull, Paper, Blend };

// The task with some directions removed in the singular frame (paper §2.2), written out for
// checking and for users who want the quantities themselves: P (rows kept, orthonormal, ⟂ every
// removed direction), Jr = P J, Λr = (Jr A⁻¹ Jrᵀ)⁻¹, J̄r = A⁻¹ Jrᵀ Λr, Nr = I − J̄r Jr.
using TaskDirections = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 6>;
struct ReducedTask {
  int rows = 6;
  Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 6, 6> P;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxDof> Jr;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> Lambda_r;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, 6> Jbar_r;
  MatrixX N_r;
};
// Not for the control cycle's hot path (the controller uses an equivalent, cheaper form), but it
// does not allocate either. `removed` has k <= 5 linearly independent columns.
void reducedTask(const ModelState& ms, const TaskDirections& removed, ReducedTask& out);

const char* controlLawName(ControlLaw law);
// Parses a name; false if unknown.
bool parseControlLaw(const std::string& name, ControlLaw& law);
const std::vector<std::string>& controlLawNames();
// A law name or an ablation variant ("paper+band", "paper+slide", "paper+servo", "paper+anchor"):
// sets cfg.law and cfg.handling. False if unknown.
struct ControllerConfig;
bool parseController(const std::string& name, ControllerConfig& cfg);
const std::vector<std::string>& ablationNames();

// What a law does at the singular regions beyond removing the direction, one switch per change:
// `paper` has exit_damping; `blend` (ours) has the other four instead. The ablation variants
// "paper+band", "paper+slide", "paper+servo" and "paper+anchor" are the paper's law with one of
// blend's changes (parseController).
struct RegionHandling {
  bool exit_damping = false;     // re-introduce the error along the singular direction after an exit
  bool band = false;             // fade the removal in over a band inside the region
  bool slide = false;            // inside a type-1 region the reference slides with the arm along it
  bool bounded_type2 = false;    // the type-2 servo on joint 4 on a bounded rate and acceleration
  bool anchored_replan = false;  // the exit re-plan starts from the desired state moved along the
                                 // singular direction (generator), at every type-1 exit
};
RegionHandling handlingFor(ControlLaw law);

struct ControllerConfig {
  ControlLaw law = ControlLaw::Paper;
  std::optional<RegionHandling> handling;  // unset: handlingFor(law)
  // Task-space gains, per axis of W: [x y z] position (1/s², 1/s), [rx ry rz] orientation.
  Vector3d kp_position = Vector3d::Constant(400.0);
  Vector3d kv_position = Vector3d::Constant(40.0);
  Vector3d kp_orientation = Vector3d::Constant(400.0);
  Vector3d kv_orientation = Vector3d::Constant(40.0);
  double null_damping = 10.0;        // Kn, 1/s: joint damping in the null space
  double type1_gain = 1600.0;        // V0 = ½ k (|s|ε − s_t)² for |s| < s_t, |s|ε = √(s² + (0.2 s0)²)
                                     // (k in rad²/(s² m²) for factors in metres)
  double type1_exit_margin = 0.25;   // s_t = s0 (1 + margin): the potential's minimum lies just outside
                                     // the region, so the null motion carries the arm across s0
  double type2_gain = 6400.0;        // V0 = ½ k δ4², δ4: joint-4 angle to the orthogonal wrist (1/s²)
  double type2_max_rate = 1.0;           // blend: the type-2 servo's rate bound, rad/s
  double type2_max_acceleration = 30.0;  // blend: its acceleration bound, rad/s² (0: the paper's servo)
  double exit_damping_time = 0.2;    // s, paper: the error and rate along the singular direction at a
                                     // type-2 exit are re-introduced over this time
  double dls_epsilon = 0.02;         // ε on the smallest eigenvalue of Λ⁻¹ (1/kg or 1/(kg m²))
  double dls_lambda_max2 = 0.02;     // λ²max
  double blend_width = 0.5;          // w: the band is s0 (1 − w) ≤ |s| ≤ s0
  double slide_ramp_time = 0.05;     // s, blend: the reference starts sliding along a type-1
                                     // direction over this time after the entry
  // Friction handling (friction.hpp, docs/method.md): `friction_compensation` switches the model's
  // friction feed-forward (viscous and Coulomb parts of `friction`; off for a frictionless plant);
  // applying the disturbance estimate (the integral action) is `friction.observer`, independent
  // of it. The arm's JointObserver must run with frictionFor(cfg).
  bool friction_compensation = true;
  FrictionConfig friction;
  double hold_damping = 20.0;        // N m s/rad, the hold used if the law produced a non-finite torque
  // Torque limits: each joint's command is clamped at this fraction of its URDF effort limit
  // (0: no clamp; the plant saturates at its limits anyway and counts it).
  double torque_limit_fraction = 0.0;
};

// What the controller did in one cycle.
struct ControllerStatus {
  int removed_directions = 0;  // rows removed in the singular frame
  double blend = 0.0;          // weight of the more-reduced law (blend only)
  bool exit_damping = false;   // paper: a type-2 exit's error is being re-introduced
  bool held = false;           // the law produced a non-finite torque: gravity hold sent instead
  int clamped = 0;             // joints clamped at torque_limit_fraction × effort
  Vector6 error = Vector6::Zero();  // e = [p_d − p; orientation error], W frame
};

// The friction handling a configuration applies, which is also the configuration of the arm's
// joint observer it expects (joint_observer.hpp): without the friction feed-forward (a frictionless
// plant, or the ablation) neither the viscous nor the Coulomb part is added, and no joint is taken
// as held by stiction; the observers stay.
FrictionConfig frictionFor(const ControllerConfig& cfg);

class OperationalSpaceController {
 public:
  OperationalSpaceController(const Model& model, const ControllerConfig& cfg);

  // Forget the exit-damping memory (call before a new run, or when taking over the command path).
  void reset();
  // Real-time: no allocation, no throw. tau has model.dof() entries on return, always finite.
  // The friction handling reads the arm observer's estimates in ms (ms.observed: run a
  // JointObserver on the same arm before; without them the law damps with ms.qd and nothing is
  // integrated).
  void update(double t, const ModelState& ms, const RegionState& rs, const TaskReference& ref, VectorX& tau,
              ControllerStatus& status);

  const ControllerConfig& config() const { return cfg_; }

 private:
  using Dirs = TaskDirections;
  // Γ for the directions in `removed` (k columns, k = 0: the full law).
  void law(const ModelState& ms, const Dirs& removed, const Vector6& Fstar, const VectorX& qdd0, VectorX& tau);
  void nullAcceleration(const ModelState& ms, const RegionState& rs, const TaskReference& ref,
                        const std::array<double, kMaxRegions>& weight, VectorX& qdd0) const;

  const Model& model_;
  ControllerConfig cfg_;
  RegionHandling handling_;
  int n_;
  Eigen::LLT<MatrixX> A_llt_;
  MatrixX6 Ainv_Jt_;
  Matrix6 Linv_;
  Eigen::HouseholderQR<Dirs> qr_;
  // Exit damping (paper, type 2).
  std::array<bool, kMaxRegions> was_active_{};
  std::array<double, kMaxRegions> entered_at_{};
  double exit_time_ = -1.0;
  Vector6 exit_error_ = Vector6::Zero();
  Vector6 exit_rate_ = Vector6::Zero();
  Vector6 exit_accel_ = Vector6::Zero();
  FrictionCompensator friction_;
  ModelState ms_rate_;  // the measured state with the observer's joint rate
  VectorX tau_a_, tau_b_, qdd0_;
};

}  // namespace singularis
