// The arm's joint observer: its joint-rate estimate and its disturbance estimate (the integral
// action of the friction handling, friction.hpp), one per arm, driven by what the arm measures:
// the encoder angles and the torque its drives applied over the last interval (the plant's
// `tau_applied`; on a real arm the measured motor currents). It is a property of the arm, not of a
// control law, so it runs in the joint-state path (the kinematics component; `singularis sim`'s
// loop) and publishes its estimates in the model state (ModelState::qd_observed, ::disturbance).
// Every controller reads the same estimate, active or standby, so a controller switch hands over
// nothing: the estimate does not restart, and the torque a law did not choose (another law's, a
// take-over's fade, the plant's hold) is seen as what it is, an applied torque, never taken for a
// disturbance.
//
// Two parts (constants in FrictionConfig):
//   rate      (rate_observer) a per-joint tracking filter of the measured angle y = ms.q driven by
//             the model's acceleration over the last interval,
//               a = A⁻¹(τ_applied − τ_v − b − g + d̂)   (τ_v: the model's viscous friction at the last
//                                                      rate estimate, when the friction is known)
//             with its three poles at r = e^{−ωT} (ω = rate_observer_bandwidth); knowing the
//             acceleration it does not lag on a changing rate, so ω can be well below the sensor
//             chain's 150 rad/s and the encoder noise reaching the damping falls with it.
//             Off: the sensor chain's rate (ms.qd).
//   observer  the disturbance estimate d̂: the joint torque the model does not explain over the last
//             interval, m = A (v̂_k − v̂_{k−1})/T + b + g − (τ_applied − τ_v) (A, b + g at the state
//             the torque was applied at), filtered by two first-order stages at observer_bandwidth
//             (observer_rest_bandwidth on a joint at rest, |v̂| < observer_rest_rate, whose
//             acceleration is taken as 0: the measured one is quantisation noise). In motion it
//             estimates the friction beyond the viscous model and unmodelled loads (a payload); at
//             rest, where stiction holds the joint, m is minus the net torque applied beyond
//             gravity, so the estimate integrates the controllers' demand until the joint breaks
//             away. Anti-windup: each stage is clamped per joint at the Coulomb level +
//             observer_load_fraction × the effort limit, and within observer_limit_margin of a
//             joint stop it may not grow towards the stop. The controllers subtract d̂ from their
//             command (friction.hpp: FrictionCompensator) and feed the viscous model forward at
//             the same rate (`viscous`), which is why τ_v is taken out of m here.
//
// Real-time: update() is free of allocation and throws; a non-finite input resets the part it
// would poison (no estimate is ever non-finite).
#pragma once

#include "singularis/control/friction.hpp"
#include "singularis/control/state.hpp"

#include <Eigen/Cholesky>

#include <vector>

namespace singularis {

class JointObserver {
 public:
  // cfg: rate_observer, observer, viscous (the viscous model is fed forward by the controllers),
  // observer_rest_rate (0: no stiction to hold a joint) and the observers' constants.
  JointObserver(const Model& model, const FrictionConfig& cfg);
  void reset();
  // Cycle at time t: ms is the model state at the measured angles (q, qd, A, b, g, from
  // computeModelState), tau_applied the torque the drives applied over the interval that led to it
  // (zero before the first step). Writes ms.qd_observed, ms.disturbance (zero when the observer is
  // off) and sets ms.observed.
  void update(double t, const VectorX& tau_applied, ModelState& ms);
  const VectorX& rate() const { return rate_; }
  const VectorX& disturbance() const { return d2_; }
  const FrictionConfig& config() const { return cfg_; }

 private:
  const Model& model_;
  FrictionConfig cfg_;
  int n_;
  VectorX applied_, viscous_, v_prev_, d1_, d2_, bound_, effort_, scratch_, lower_, upper_;
  VectorX y_hat_, rate_, a_hat_, moving_, accel_, bg_prev_, coulomb_;
  MatrixX A_prev_;  // A, b + g and A's factor at the previous cycle's state
  Eigen::LLT<MatrixX> llt_, llt_prev_;
  std::vector<bool> has_limits_;
  double t_prev_ = 0.0;
  bool primed_ = false;  // the previous cycle's state and rate are known
};

}  // namespace singularis
