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
    {"observer-sensor-rate", false, true, CoulombCompensation::None, true},
    {"off", false, false, CoulombCompensation::None, false},
};

inline double clampAbs(double x, double b) { return std::max(-b, std::min(b, x)); }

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
    : model_(model), cfg_(cfg), n_(model.dof()) {
  for (VectorX* v : {&ff_, &sign_, &target_, &scratch_}) v->setZero(n_);
  reset();
}

void FrictionCompensator::reset() {
  primed_ = false;
  sign_.setZero();
  target_.setZero();
  ff_.setZero();
}

void FrictionCompensator::compensate(double t, const ModelState& ms, const Eigen::LLT<MatrixX>& A_llt, VectorX& tau) {
  const double dt = t - t_prev_;
  const double h = primed_ && dt > 0.0 && dt <= cfg_.max_gap && ms.q.allFinite() && ms.qd.allFinite() ? dt : 0.0;
  t_prev_ = t;
  // The law's acceleration, for the Coulomb designs that read the law's intent.
  if (cfg_.coulomb != CoulombCompensation::None) {
    scratch_ = tau - ms.b - ms.g;
    scratch_ = A_llt.solve(scratch_);
  }
  // Feed-forward of the model's friction, written as the old compensation was, G (B G q̇ + Tc·c), so
  // that "intent" gives the old compensation's torques to the last bit (and the viscous term is
  // the joint observer's to the last bit: joint_observer.cpp).
  for (int i = 0; i < n_; ++i) {
    const Motor& mo = model_.bodies[static_cast<size_t>(i)].motor;
    const double G = std::abs(mo.gear_ratio), qd = ms.qd[i];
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
        const double step = cfg_.coulomb_reversal_time > 0.0 ? 2.0 * h / cfg_.coulomb_reversal_time : 2.0;
        sign_[i] += clampAbs(target_[i] - sign_[i], step);
        coulomb = (sign_[i] >= 0.0 ? mo.coulomb_positive : -mo.coulomb_negative) * sign_[i];
        break;
      }
    }
    ff_[i] = G * (viscous + coulomb);
  }
  if (!ff_.allFinite()) ff_.setZero();
  for (int i = 0; i < n_; ++i) tau[i] += ff_[i];
  if (cfg_.observer && ms.observed) tau -= ms.disturbance;
  primed_ = true;
}

}  // namespace singularis
