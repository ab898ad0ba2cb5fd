#include "singularis/control/joint_observer.hpp"

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

inline double clampAbs(double x, double b) { return std::max(-b, std::min(b, x)); }
// Quintic smoothstep on [0, 1].
inline double smooth(double x) {
  if (!(x > 0.0)) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

}  // namespace

JointObserver::JointObserver(const Model& model, const FrictionConfig& cfg)
    : model_(model), cfg_(cfg), n_(model.dof()), A_prev_(MatrixX::Identity(model.dof(), model.dof())),
      llt_(model.dof()), llt_prev_(model.dof()) {
  for (VectorX* v : {&applied_, &viscous_, &v_prev_, &d1_, &d2_, &bound_, &effort_, &scratch_, &lower_, &upper_,
                     &y_hat_, &rate_, &a_hat_, &moving_, &accel_, &bg_prev_, &coulomb_})
    v->setZero(n_);
  has_limits_.assign(static_cast<size_t>(n_), false);
  llt_prev_.compute(A_prev_);
  const VectorX effort = model.effortLimits();
  for (int i = 0; i < n_; ++i) {
    const Body& b = model.bodies[static_cast<size_t>(i)];
    const double G = std::abs(b.motor.gear_ratio);
    const double coulomb = G * std::max(std::abs(b.motor.coulomb_positive), std::abs(b.motor.coulomb_negative));
    effort_[i] = effort[i] > 0.0 ? effort[i] : 0.0;
    // A joint without an effort limit: the load allowance of a 100 N m joint (no rating to scale).
    coulomb_[i] = coulomb;
    bound_[i] = coulomb + cfg.observer_load_fraction * (effort_[i] > 0.0 ? effort_[i] : 100.0);
    has_limits_[static_cast<size_t>(i)] = b.upper > b.lower;
    lower_[i] = b.lower;
    upper_[i] = b.upper;
  }
  reset();
}

void JointObserver::reset() {
  primed_ = false;
  d1_.setZero();
  d2_.setZero();
  viscous_.setZero();
}

void JointObserver::update(double t, const VectorX& tau_applied, ModelState& ms) {
  // The torque applied over the last interval, as the drives can apply it (at most the effort limit).
  for (int i = 0; i < n_; ++i) {
    const double x = i < tau_applied.size() && std::isfinite(tau_applied[i]) ? tau_applied[i] : 0.0;
    applied_[i] = effort_[i] > 0.0 ? clampAbs(x, effort_[i]) : x;
  }
  const double dt = t - t_prev_;
  const bool step = primed_ && llt_prev_.info() == Eigen::Success && dt > 0.0 && dt <= cfg_.max_gap &&
                    ms.q.allFinite() && ms.qd.allFinite();
  // Which joints stiction holds: those at rest (|q̇| of the last estimate below observer_rest_rate;
  // a quintic smoothstep up to it) that have a Coulomb level at all (with none, or
  // observer_rest_rate 0, none is held). For them the acceleration is taken as 0 (the measured one
  // is quantisation noise) and the observer runs at its rest rate. moving_ = 1 − held.
  for (int i = 0; i < n_; ++i) {
    double held = 0.0;
    if (cfg_.observer_rest_rate > 0.0 && coulomb_[i] > 0.0) held = 1.0 - smooth(std::abs(rate_[i]) / cfg_.observer_rest_rate);
    moving_[i] = std::isfinite(held) ? 1.0 - held : 1.0;
  }
  // The rate: the model-driven tracking filter on the measured angles, or the sensor chain's rate.
  if (!cfg_.rate_observer) {
    rate_ = ms.qd;
  } else if (!step || !y_hat_.allFinite() || !rate_.allFinite()) {
    y_hat_ = ms.q;  // (re)start at the measurement and the sensor chain's rate
    rate_ = ms.qd;
    a_hat_.setZero();
  } else {
    // The three poles of the error dynamics (I − K H) F (states y, v, a; F the constant-
    // acceleration step, H = [1 0 0]) at r = e^{−ωT}: det(zI − (I − KH)F) = (z − r)³ gives
    // k1 = 1 − r³, k2 = 3 (1 − r)² (1 + r) / (2T), k3 = (1 − r)³ / T².
    const double r = std::exp(-cfg_.rate_observer_bandwidth * dt);
    const double k1 = 1.0 - r * r * r, k2 = 1.5 * (1.0 - r) * (1.0 - r) * (1.0 + r) / dt,
                 k3 = (1.0 - r) * (1.0 - r) * (1.0 - r) / (dt * dt);
    // The model's acceleration over the last interval, at the state the torque was applied at (the
    // plant's step is semi-implicit Euler from there).
    scratch_ = applied_ - viscous_ - bg_prev_;
    if (cfg_.observer) scratch_ += d2_;
    scratch_ = llt_prev_.solve(scratch_);
    for (int i = 0; i < n_; ++i) {
      const double a = moving_[i] * (std::isfinite(scratch_[i]) ? scratch_[i] : 0.0) + a_hat_[i];
      const double y_pred = y_hat_[i] + dt * rate_[i] + 0.5 * dt * dt * a;
      const double v_pred = rate_[i] + dt * a;
      const double rho = ms.q[i] - y_pred;
      y_hat_[i] = y_pred + k1 * rho;
      rate_[i] = v_pred + k2 * rho;
      a_hat_[i] += k3 * rho;
    }
  }
  // The disturbance of the last interval, from the rate's change and the torque applied.
  if (cfg_.observer && step && v_prev_.allFinite() && rate_.allFinite()) {
    accel_ = moving_.cwiseProduct(rate_ - v_prev_) / dt;
    scratch_ = A_prev_ * accel_;
    scratch_ += bg_prev_ - (applied_ - viscous_);
    for (int i = 0; i < n_; ++i) {
      const double bw = cfg_.observer_bandwidth + (1.0 - moving_[i]) * (cfg_.observer_rest_bandwidth - cfg_.observer_bandwidth);
      const double k = std::min(1.0, bw * dt);
      const double d1 = clampAbs(d1_[i] + k * (scratch_[i] - d1_[i]), bound_[i]);
      const double d2 = clampAbs(d2_[i] + k * (d1 - d2_[i]), bound_[i]);
      // Anti-windup at a joint stop: the stop's torque is a disturbance the observer would
      // compensate by pushing harder into the stop.
      const bool at_lower = has_limits_[static_cast<size_t>(i)] && ms.q[i] <= lower_[i] + cfg_.observer_limit_margin;
      const bool at_upper = has_limits_[static_cast<size_t>(i)] && ms.q[i] >= upper_[i] - cfg_.observer_limit_margin;
      if ((at_lower && d2 > d2_[i]) || (at_upper && d2 < d2_[i])) continue;
      d1_[i] = d1;
      d2_[i] = d2;
    }
    if (!d2_.allFinite() || !d1_.allFinite()) {
      d1_.setZero();
      d2_.setZero();
    }
  }
  // The viscous model the controllers feed forward at this rate (written as FrictionCompensator
  // writes it, so that the two agree to the last bit): taken out of the next interval's torque.
  for (int i = 0; i < n_; ++i) {
    const Motor& mo = model_.bodies[static_cast<size_t>(i)].motor;
    const double G = std::abs(mo.gear_ratio);
    viscous_[i] = cfg_.viscous ? G * (mo.viscous * G * rate_[i] + 0.0) : 0.0;
  }
  if (!viscous_.allFinite()) viscous_.setZero();
  v_prev_ = rate_;
  primed_ = v_prev_.allFinite();
  t_prev_ = t;
  A_prev_ = ms.A;
  bg_prev_ = ms.b + ms.g;
  llt_.compute(ms.A);
  llt_prev_ = llt_;
  ms.qd_observed = rate_;
  if (cfg_.observer)
    ms.disturbance = d2_;
  else
    ms.disturbance.setZero();
  ms.observed = true;
}

}  // namespace singularis
