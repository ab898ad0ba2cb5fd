#include "singularis/control/friction.hpp"

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

struct Preset {
  const char* name;
  bool rate_observer;
  bool viscous;
  CoulombCompensation coulomb;
  bool observer;
};
constexpr Preset kPresets[] = {
    {"observer", true, true, CoulombCompensation::None, true},
    {"intent", false, true, CoulombCompensation::Intent, false},
    {"rate-limited", false, true, CoulombCompensation::RateLimited, false},
    {"rate-limited+observer", false, true, CoulombCompensation::RateLimited, true},
    {"intent+observer", false, true, CoulombCompensation::Intent, true},
    {"observer-sensor-rate", false, true, CoulombCompensation::None, true},
    {"off", false, false, CoulombCompensation::None, false},
};

inline double clampAbs(double x, double b) { return std::max(-b, std::min(b, x)); }
// Quintic smoothstep on [0, 1].
inline double smooth(double x) {
  if (!(x > 0.0)) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

}  // namespace

bool parseFrictionHandling(const std::string& name, FrictionConfig& cfg) {
  for (const auto& p : kPresets)
    if (name == p.name) {
      cfg.rate_observer = p.rate_observer;
      cfg.viscous = p.viscous;
      cfg.coulomb = p.coulomb;
      cfg.observer = p.observer;
      return true;
    }
  return false;
}

const std::vector<std::string>& frictionHandlingNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : kPresets) v.emplace_back(p.name);
    return v;
  }();
  return names;
}

std::string frictionHandlingName(const FrictionConfig& cfg) {
  for (const auto& p : kPresets)
    if (cfg.rate_observer == p.rate_observer && cfg.viscous == p.viscous && cfg.coulomb == p.coulomb &&
        cfg.observer == p.observer)
      return p.name;
  return "custom";
}

bool setFrictionConstant(FrictionConfig& cfg, const std::string& name, double value, std::string& error) {
  struct Field {
    const char* name;
    double FrictionConfig::*member;
    double lo, hi;
  };
  static const Field kFields[] = {
      {"rate_observer_bandwidth", &FrictionConfig::rate_observer_bandwidth, 1.0, 500.0},
      {"intent_epsilon", &FrictionConfig::intent_epsilon, 1e-6, 10.0},
      {"intent_time", &FrictionConfig::intent_time, 0.0, 10.0},
      {"coulomb_moving_rate", &FrictionConfig::coulomb_moving_rate, 0.0, 10.0},
      {"coulomb_demand_threshold", &FrictionConfig::coulomb_demand_threshold, 0.0, 1e3},
      {"coulomb_reversal_time", &FrictionConfig::coulomb_reversal_time, 0.0, 10.0},
      {"observer_bandwidth", &FrictionConfig::observer_bandwidth, 0.0, 500.0},
      {"observer_rest_bandwidth", &FrictionConfig::observer_rest_bandwidth, 0.0, 500.0},
      {"observer_rest_rate", &FrictionConfig::observer_rest_rate, 0.0, 10.0},
      {"observer_load_fraction", &FrictionConfig::observer_load_fraction, 0.0, 1.0},
      {"observer_limit_margin", &FrictionConfig::observer_limit_margin, 0.0, 1.0},
      {"max_gap", &FrictionConfig::max_gap, 1e-4, 10.0},
  };
  std::string names;
  for (const auto& f : kFields) {
    if (name == f.name) {
      if (!(value >= f.lo && value <= f.hi)) {
        error = name + " = " + std::to_string(value) + ": expected a value in [" + std::to_string(f.lo) + ", " +
                std::to_string(f.hi) + "]";
        return false;
      }
      cfg.*f.member = value;
      return true;
    }
    names += (names.empty() ? "" : ", ") + std::string(f.name);
  }
  error = "unknown constant '" + name + "' (valid: " + names + ")";
  return false;
}

FrictionCompensator::FrictionCompensator(const Model& model, const FrictionConfig& cfg)
    : model_(model), cfg_(cfg), n_(model.dof()), A_prev_(MatrixX::Identity(model.dof(), model.dof())),
      llt_prev_(model.dof()) {
  for (VectorX* v : {&ff_, &ff_prev_, &sent_, &v_prev_, &d1_, &d2_, &bound_, &effort_, &sign_, &target_, &scratch_,
                     &lower_, &upper_, &y_hat_, &rate_, &a_hat_, &moving_, &accel_, &bg_prev_, &coulomb_})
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

void FrictionCompensator::reset() {
  primed_ = false;
  d1_.setZero();
  d2_.setZero();
  sign_.setZero();
  target_.setZero();
  ff_.setZero();
  ff_prev_.setZero();
}

void FrictionCompensator::observe(double t, const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt) {
  const double dt = t - t_prev_;
  const bool step = primed_ && llt_prev_.info() == Eigen::Success && dt > 0.0 && dt <= cfg_.max_gap && ms.q.allFinite() && ms.qd.allFinite();
  h_ = step ? dt : 0.0;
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
    scratch_ = sent_ - ff_prev_ - bg_prev_;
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
  // The disturbance of the last interval, from the rate's change and the torque sent.
  if (cfg_.observer && step && v_prev_.allFinite() && rate_.allFinite()) {
    accel_ = moving_.cwiseProduct(rate_ - v_prev_) / dt;
    scratch_ = A_prev_ * accel_;
    scratch_ += bg_prev_ - (sent_ - ff_prev_);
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
  v_prev_ = rate_;
  if (!v_prev_.allFinite()) primed_ = false;
  t_prev_ = t;
  A_prev_ = ms.A;
  bg_prev_ = ms.b + ms.g;
  llt_prev_ = A_llt;
}

void FrictionCompensator::compensate(const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt, VectorX& tau) {
  // The law's acceleration (with the observer's push for the rate-limited sign: what the arm is
  // asked to do, friction aside), for the Coulomb designs that read the law's intent.
  if (cfg_.coulomb != CoulombCompensation::None) {
    scratch_ = tau - ms.b - ms.g;
    if (cfg_.observer && cfg_.coulomb == CoulombCompensation::RateLimited) scratch_ -= d2_;
    scratch_ = A_llt.solve(scratch_);
  }
  // Feed-forward of the model's friction, written as the old compensation was, G (B G q̇ + Tc·c), so
  // that "intent" gives the old compensation's torques to the last bit.
  for (int i = 0; i < n_; ++i) {
    const Motor& mo = model_.bodies[static_cast<size_t>(i)].motor;
    const double G = std::abs(mo.gear_ratio), qd = rate_[i];
    const double viscous = cfg_.viscous ? mo.viscous * G * qd : 0.0;
    double coulomb = 0.0;
    switch (cfg_.coulomb) {
      case CoulombCompensation::None:
        break;
      case CoulombCompensation::Intent: {
        const double v = qd + cfg_.intent_time * scratch_[i];
        const double tc = v >= 0.0 ? mo.coulomb_positive : mo.coulomb_negative;
        coulomb = tc * std::tanh(std::abs(v) / cfg_.intent_epsilon);
        break;
      }
      case CoulombCompensation::RateLimited: {
        if (std::abs(qd) >= cfg_.coulomb_moving_rate)
          target_[i] = qd > 0.0 ? 1.0 : -1.0;
        else if (std::abs(scratch_[i]) >= cfg_.coulomb_demand_threshold)
          target_[i] = scratch_[i] > 0.0 ? 1.0 : -1.0;
        const double step = cfg_.coulomb_reversal_time > 0.0 ? 2.0 * h_ / cfg_.coulomb_reversal_time : 2.0;
        sign_[i] += clampAbs(target_[i] - sign_[i], step);
        coulomb = (sign_[i] >= 0.0 ? mo.coulomb_positive : -mo.coulomb_negative) * sign_[i];
        break;
      }
    }
    ff_[i] = G * (viscous + coulomb);
  }
  if (!ff_.allFinite()) ff_.setZero();
  for (int i = 0; i < n_; ++i) tau[i] += ff_[i];
  if (cfg_.observer) tau -= d2_;
  primed_ = true;
}

void FrictionCompensator::record(const VectorX& tau_sent) {
  for (int i = 0; i < n_; ++i) {
    const double x = std::isfinite(tau_sent[i]) ? tau_sent[i] : 0.0;
    sent_[i] = effort_[i] > 0.0 ? clampAbs(x, effort_[i]) : x;
  }
  ff_prev_ = ff_;
}

void FrictionCompensator::preload(const VectorX& d, VectorX& rest) {
  rest = d;
  if (!cfg_.observer) return;
  for (int i = 0; i < n_; ++i) {
    const double x = std::isfinite(d[i]) ? clampAbs(d[i], bound_[i]) : 0.0;
    d1_[i] = d2_[i] = x;
    rest[i] = d[i] - x;
  }
}

}  // namespace singularis
