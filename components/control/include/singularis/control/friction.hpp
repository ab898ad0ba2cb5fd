// Joint friction handling, shared by every operational-space law (a fair comparison: every law
// gets the same): what is added to the law's torque Γ so that the joints' friction and unmodelled
// loads (a payload) do not show in the task, and which joint rate the law damps with.
// docs/method.md ("Friction handling") gives the measurements behind every choice and constant.
//
// The estimates come from the arm's joint observer (joint_observer.hpp), one per arm in the
// joint-state path, published in the model state: its joint rate (ModelState::qd_observed) and its
// disturbance estimate (ModelState::disturbance, the integral action). A controller only chooses
// what it applies of them, so every controller of a switch group applies the same estimate and a
// switch hands over nothing. Four parts, each a switch of FrictionConfig:
//   rate      (rate_observer) the law damps with the observer's rate; off: the sensor chain's rate
//             (ms.qd). The model's coupling terms (b, J̇q̇) keep the sensor chain's rate.
//   viscous   the model's viscous friction at that rate, +|G|² B q̇ (the observer takes the same
//             term out of the torque it is given, so the two must agree: JointObserver's config).
//   coulomb   a feed-forward of the model's Coulomb level Tc (joint side |G| Tc±):
//             None         none (the disturbance observer carries it): the default;
//             Intent       the old compensation, kept for the ablation: Tc at the *intended* rate
//                          v = q̇ + T q̈_law, smoothed by tanh(|v|/ε): at rest it follows the sign
//                          of the law's acceleration, so a sign change of that acceleration (or its
//                          noise) flips ±Tc within a cycle;
//             RateLimited  a sign state c ∈ [−1, 1] per joint, Tc·c: its target is the sign of the
//                          rate when |q̇| ≥ coulomb_moving_rate, at rest the sign of the law's
//                          acceleration once it is beyond coulomb_demand_threshold (hysteresis:
//                          below it the target is kept); c moves to its target at
//                          2/coulomb_reversal_time per second at most.
//             A Coulomb feed-forward is not combined with the observer: the arm's observer sees it
//             in the applied torque as a torque like any other and would not take it out, so it
//             would push twice (no preset does).
//   observer  the disturbance estimate d̂ is subtracted from the command. Its dynamics, bounds and
//             anti-windup are the observer's (joint_observer.hpp).
//
// Real-time: every member function after construction is free of allocation and throws.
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
                                            // frictionFor() sets 0 for a frictionless plant)
  double observer_load_fraction = 0.25;     // bound: Coulomb level + this × the effort limit
  double observer_limit_margin = 0.02;      // rad: within this of a joint stop the compensation may
                                            // not grow towards the stop (the plant's stops give
                                            // < 0.01 rad at 20 % effort: docs/plant.md)
  double max_gap = 0.05;                    // s: a longer gap between two cycles restarts the observers
                                            // (and the rate-limited sign's interval)
};

// Names for the CLI and deployments: "observer" (the default: the observer's rate, viscous
// feed-forward, the disturbance estimate), "intent" (the old compensation: sensor rate, viscous +
// intent Coulomb, no observer), "rate-limited" (sensor rate, viscous + rate-limited Coulomb),
// "observer-sensor-rate" (the default with the sensor chain's rate), "off" (nothing: the sensor
// rate, no friction handling).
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
  // Whether the law damps with the arm observer's rate at ms (rate_observer set and ms observed).
  bool usesObservedRate(const ModelState& ms) const { return cfg_.rate_observer && ms.observed; }
  // Adds the friction handling to tau (the law's torque, b + g included) at time t and state ms,
  // whose qd is the rate the law used; ms.disturbance is subtracted when the observer is on and
  // ms is observed. A_llt: the factorisation of ms.A.
  void compensate(double t, const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt, VectorX& tau);
  const FrictionConfig& config() const { return cfg_; }

 private:
  const Model& model_;
  FrictionConfig cfg_;
  int n_;
  VectorX ff_, sign_, target_, scratch_;
  double t_prev_ = 0.0;
  bool primed_ = false;  // a cycle has run since the last reset (the rate limit's interval is known)
};

}  // namespace singularis
