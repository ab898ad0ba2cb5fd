// Joint friction handling, the disturbance estimate and the controller's own joint-rate estimate,
// shared by every operational-space law (a fair comparison: every law gets the same). What is added
// to the law's torque Γ so that the joints' friction and unmodelled loads (a payload) do not show
// in the task, and the joint rate the law damps with. docs/method.md ("Friction handling") gives
// the measurements behind every choice and constant.
//
// Four parts, each a switch of FrictionConfig:
//   rate      (rate_observer) the joint rate the law uses: a per-joint tracking filter of the
//             measured angle y = ms.q driven by the model's acceleration,
//               a = A⁻¹(τ_{k−1} − τ_ff,k−1 − b − g + d̂)     (the torque sent last cycle, the friction
//                                                         fed forward, the disturbance estimate)
//               predict ŷ⁻ = ŷ + T v̂ + ½T² a, v̂⁻ = v̂ + T a;  ρ = y − ŷ⁻;  ŷ = ŷ⁻ + α ρ, v̂ = v̂⁻ + (β/T) ρ
//             with α, β placing both poles of the error dynamics at the discrete image of
//             s² + 2ζωs + ω² (ω = rate_observer_bandwidth, ζ = rate_observer_damping). With the
//             acceleration known, the filter does not lag on a changing rate (the sensor chain's
//             filter, which has no model, does, by 2ζ/ω), so ω can be set well below the sensor
//             filter's 150 rad/s: the encoder noise reaching the damping term falls as ω^1.5.
//             Off: the sensor chain's rate (ms.qd). The model's coupling terms (b, J̇q̇) keep the
//             sensor chain's rate.
//   viscous   the model's viscous friction at the rate, +|G|² B q̇.
//   coulomb   a feed-forward of the model's Coulomb level Tc (joint side |G| Tc±):
//             None         none (the disturbance observer carries it): the default;
//             Intent       the old compensation, kept for the ablation: Tc at the *intended* rate
//                          v = q̇ + T q̈_law, smoothed by tanh(|v|/ε): at rest it follows the sign
//                          of the law's acceleration, so a sign change of that acceleration (or its
//                          noise) flips ±Tc within a cycle;
//             RateLimited  a sign state c ∈ [−1, 1] per joint, Tc·c: its target is the sign of the
//                          rate when |q̇| ≥ coulomb_moving_rate, at rest the sign of the law's
//                          acceleration (with the observer's push) once it is beyond
//                          coulomb_demand_threshold (hysteresis: below it the target is kept); c
//                          moves to its target at 2/coulomb_reversal_time per second at most.
//   observer  the disturbance observer (the integral action): the joint torque the model does not
//             explain over the last interval, m = A (v̂_k − v̂_{k−1})/T + b + g − (τ_{k−1} −
//             τ_ff,k−1) (τ_{k−1} clamped at the effort limits, as the plant applies it), filtered
//             by two first-order stages at observer_bandwidth (its response to a step starts with
//             zero slope), and subtracted from the command. In motion it estimates the friction
//             the feed-forward does not model and the payload's torques; at rest, where stiction
//             holds the joint, m is minus the net torque the law asks for, so the estimate
//             integrates that demand until the joint breaks away, and at breakaway it equals the
//             stiction (no surplus torque: no stick-slip hunting). It integrates nothing along a
//             direction the law does not ask for (a removed singular direction), so it needs no
//             freezing there; it is a property of the arm, not of the law, so region switches do
//             not touch it. Anti-windup: each stage is clamped per joint at the model's Coulomb
//             level + observer_load_fraction × the effort limit, the torque it is given is the one
//             the plant can apply, and near a joint stop it may not push further into the stop.
//
// Real-time: every member function after construction is free of allocation and throws; a
// non-finite input resets the part it would poison (no estimate is ever non-finite).
#pragma once

#include "singularis/control/state.hpp"

#include <Eigen/Cholesky>

#include <string>
#include <vector>

namespace singularis {

enum class CoulombCompensation { None, Intent, RateLimited };

struct FrictionConfig {
  bool rate_observer = true;
  bool viscous = true;
  CoulombCompensation coulomb = CoulombCompensation::None;
  bool observer = true;
  // Rate observer.
  double rate_observer_bandwidth = 50.0;    // ω, rad/s: the triple pole of its error dynamics
  // Intent (the old compensation).
  double intent_epsilon = 0.01;  // ε, rad/s: tanh(|v|/ε)
  double intent_time = 0.1;      // T, s: v = q̇ + T q̈_law
  // RateLimited.
  double coulomb_moving_rate = 0.01;        // rad/s: |q̇| from which the joint counts as moving (the
                                            // sensor rate's noise at 1 count is ~1.5e-3 rad/s)
  double coulomb_demand_threshold = 0.5;    // rad/s²: at rest the sign follows the law's acceleration
                                            // only beyond this (its noise at 1 count is ~0.1)
  double coulomb_reversal_time = 0.1;       // s: a full reversal of the sign state takes this long
  // Disturbance observer.
  double observer_bandwidth = 20.0;         // rad/s, each of the two stages, on a moving joint
  double observer_rest_bandwidth = 60.0;    // rad/s, on a joint at rest (the integral action's rate)
  double observer_rest_rate = 0.01;         // rad/s: below this |q̇| a joint is at rest (0: never;
                                            // the controller sets 0 for a frictionless plant)
  double observer_load_fraction = 0.25;     // bound: Coulomb level + this × the effort limit
  double observer_limit_margin = 0.02;      // rad: within this of a joint stop the compensation may
                                            // not grow towards the stop (the plant's stops give
                                            // < 0.01 rad at 20 % effort: docs/plant.md)
  double max_gap = 0.05;                    // s: a longer gap between two cycles restarts the observers
};

// Names for the CLI and deployments: "observer" (the default: rate observer, viscous feed-forward,
// disturbance observer), "intent" (the old compensation: sensor rate, viscous + intent Coulomb, no
// observer), "rate-limited" (sensor rate, viscous + rate-limited Coulomb), "rate-limited+observer",
// "intent+observer", "observer-sensor-rate" (the default with the sensor chain's rate), "off"
// (nothing: the sensor rate, no friction handling).
bool parseFrictionHandling(const std::string& name, FrictionConfig& cfg);
const std::vector<std::string>& frictionHandlingNames();
// The preset's name, "custom" when it is none.
std::string frictionHandlingName(const FrictionConfig& cfg);
// Sets one numeric constant by its field name (rate_observer_bandwidth, observer_bandwidth, ...):
// false with `error` naming the field and its valid range when the name is unknown or the value
// is out of range.
bool setFrictionConstant(FrictionConfig& cfg, const std::string& name, double value, std::string& error);

class FrictionCompensator {
 public:
  FrictionCompensator(const Model& model, const FrictionConfig& cfg);
  void reset();
  // Start of a cycle at time t: advances the rate observer on the measured angles ms.q and the
  // disturbance observer. A_llt: the factorisation of ms.A.
  void observe(double t, const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt);
  // The joint rate the law should use this cycle (the rate observer's, or ms.qd).
  const VectorX& rate() const { return rate_; }
  // Adds the friction handling to tau (the law's torque, b + g included) at the state ms (with
  // the rate above). Then call record() with the torque sent.
  void compensate(const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt, VectorX& tau);
  // The torque actually sent this cycle (after any clamp, hold or take-over offset).
  void record(const VectorX& tau_sent);
  // Sets the disturbance estimate (both stages) to d, clamped at the bounds: a take-over starts
  // from the torque the plant applied (osc_controller). Returns the part that was not taken.
  void preload(const VectorX& d, VectorX& rest);
  // The observer's estimate of the joint disturbance torque, N m (the command carries −estimate).
  const VectorX& disturbance() const { return d2_; }
  const FrictionConfig& config() const { return cfg_; }

 private:
  const Model& model_;
  FrictionConfig cfg_;
  int n_;
  VectorX ff_, ff_prev_, sent_, v_prev_, d1_, d2_, bound_, effort_, sign_, target_, scratch_, lower_, upper_;
  VectorX y_hat_, rate_, a_hat_, moving_, accel_, bg_prev_, coulomb_;
  MatrixX A_prev_;                // A, b + g and A's factor at the previous cycle's state
  Eigen::LLT<MatrixX> llt_prev_;
  std::vector<bool> has_limits_;
  double t_prev_ = 0.0, h_ = 0.0;  // time of the last cycle, the interval since it (0: none)
  bool primed_ = false;  // the previous cycle's rate and torque are known
};

}  // namespace singularis
