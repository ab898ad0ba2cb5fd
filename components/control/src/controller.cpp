#include "singularis/control/controller.hpp"

#include "singularis/control/regions.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

struct LawName {
  ControlLaw law;
  const char* name;
};
constexpr LawName kLaws[] = {{ControlLaw::Osc, "osc"},         {ControlLaw::Dls, "dls"},
                             {ControlLaw::Reduced, "reduced"}, {ControlLaw::ReducedNull, "reduced-null"},
                             {ControlLaw::Paper, "paper"},     {ControlLaw::Blend, "blend"}};

// Quintic smoothstep on [0, 1] and its derivative.
inline double smoothstep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
inline double smoothstepDerivative(double x) {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}
inline double smoothstepSecondDerivative(double x) {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}

bool usesRegions(ControlLaw law) { return law != ControlLaw::Osc && law != ControlLaw::Dls; }
bool usesNullMotion(ControlLaw law) {
  return law == ControlLaw::ReducedNull || law == ControlLaw::Paper || law == ControlLaw::Blend;
}

}  // namespace

const char* controlLawName(ControlLaw law) {
  for (const auto& l : kLaws)
    if (l.law == law) return l.name;
  return "?";
}

FrictionConfig frictionFor(const ControllerConfig& cfg) {
  FrictionConfig f = cfg.friction;
  if (!cfg.friction_compensation) {
    f.viscous = false;
    f.coulomb = CoulombCompensation::None;
    f.observer_rest_rate = 0.0;  // no stiction to hold a joint at rest
  }
  return f;
}

bool parseControlLaw(const std::string& name, ControlLaw& law) {
  for (const auto& l : kLaws)
    if (name == l.name) {
      law = l.law;
      return true;
    }
  return false;
}

const std::vector<std::string>& controlLawNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& l : kLaws) v.emplace_back(l.name);
    return v;
  }();
  return names;
}


RegionHandling handlingFor(ControlLaw law) {
  RegionHandling h;
  h.exit_damping = law == ControlLaw::Paper;
  const bool ours = law == ControlLaw::Blend;
  h.band = h.slide = h.bounded_type2 = h.anchored_replan = ours;
  return h;
}

const std::vector<std::string>& ablationNames() {
  static const std::vector<std::string> names = {"paper+band", "paper+slide", "paper+servo", "paper+anchor"};
  return names;
}

bool parseController(const std::string& name, ControllerConfig& cfg) {
  if (parseControlLaw(name, cfg.law)) {
    cfg.handling = handlingFor(cfg.law);
    return true;
  }
  const std::string base = "paper+";
  if (name.compare(0, base.size(), base) != 0) return false;
  const std::string change = name.substr(base.size());
  RegionHandling h = handlingFor(ControlLaw::Paper);
  if (change == "band") {
    h.band = true;
  } else if (change == "slide") {
    h.slide = true;
  } else if (change == "servo") {
    h.bounded_type2 = true;
  } else if (change == "anchor") {
    h.anchored_replan = true;
  } else {
    return false;
  }
  cfg.law = ControlLaw::Paper;
  cfg.handling = h;
  return true;
}

void reducedTask(const ModelState& ms, const TaskDirections& removed, ReducedTask& out) {
  const Eigen::Index k = removed.cols();
  out.rows = static_cast<int>(6 - k);
  if (k == 0) {
    out.P.setIdentity(6, 6);
  } else {
    Eigen::HouseholderQR<TaskDirections> qr(removed);
    const Matrix6 Q = qr.householderQ();
    out.P = Q.rightCols(6 - k).transpose();
  }
  out.Jr = out.P * ms.J;
  const Eigen::LLT<MatrixX> llt(ms.A);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, 6> Ainv_JrT = llt.solve(out.Jr.transpose());
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6> Lr_inv = out.Jr * Ainv_JrT;
  out.Lambda_r = Lr_inv.ldlt().solve(Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>::Identity(out.rows, out.rows));
  out.Jbar_r = Ainv_JrT * out.Lambda_r;
  out.N_r = MatrixX::Identity(ms.A.rows(), ms.A.cols()) - out.Jbar_r * out.Jr;
}

OperationalSpaceController::OperationalSpaceController(const Model& model, const ControllerConfig& cfg)
    : model_(model),
      cfg_(cfg),
      handling_(cfg.handling ? *cfg.handling : handlingFor(cfg.law)),
      n_(model.dof()),
      A_llt_(model.dof()),
      Ainv_Jt_(MatrixX6::Zero(model.dof(), 6)),
      Linv_(Matrix6::Zero()),
      qr_(6, 6),
      friction_(model, frictionFor(cfg)),
      ms_rate_(model.dof()),
      tau_a_(VectorX::Zero(model.dof())),
      tau_b_(VectorX::Zero(model.dof())),
      qdd0_(VectorX::Zero(model.dof())) {}

void OperationalSpaceController::reset() {
  friction_.reset();
  was_active_.fill(false);
  exit_time_ = -1.0;
  exit_error_.setZero();
}

void OperationalSpaceController::law(const ModelState& ms, const Dirs& removed, const Vector6& Fstar,
                                     const VectorX& qdd0, VectorX& tau) {
  const Vector6 a_task = Fstar - ms.Jdot_qd;
  const Eigen::Index k = removed.cols();
  if (k == 0) {
    Matrix6 L = Linv_;
    if (cfg_.law == ControlLaw::Dls) {
      Eigen::SelfAdjointEigenSolver<Matrix6> es(L, Eigen::EigenvaluesOnly);
      const double sigma = es.eigenvalues()[0];
      if (sigma < cfg_.dls_epsilon) {
        const double r = std::max(0.0, sigma) / cfg_.dls_epsilon;
        L.diagonal().array() += (1.0 - r * r) * cfg_.dls_lambda_max2;
      }
    }
    const Matrix6 Lambda = L.ldlt().solve(Matrix6::Identity());
    const Vector6 y = Lambda * (a_task - ms.J * qdd0);
    tau.noalias() = ms.J.transpose() * y;
  } else {
    using Rows = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 6, 6>;
    qr_.compute(removed);
    Matrix6 Q = qr_.householderQ();
    const Rows P = Q.rightCols(6 - k).transpose();
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
    const Small Lr_inv = P * Linv_ * P.transpose();
    const Small Lambda_r = Lr_inv.ldlt().solve(Small::Identity(6 - k, 6 - k));
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, kMaxDof> Jr = P * ms.J;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> y = Lambda_r * (P * a_task - Jr * qdd0);
    tau.noalias() = Jr.transpose() * y;
  }
  tau.noalias() += ms.A * qdd0;
  tau += ms.b + ms.g;
}

void OperationalSpaceController::nullAcceleration(const ModelState& ms, const RegionState& rs,
                                                  const TaskReference& ref,
                                                  const std::array<double, kMaxRegions>& weight,
                                                  VectorX& qdd0) const {
  qdd0 = -cfg_.null_damping * ms.qd;
  if (!usesNullMotion(cfg_.law)) return;
  for (int i = 0; i < rs.count; ++i) {
    const Region& r = rs.regions[i];
    if (weight[i] <= 0.0) continue;
    if (r.type == 1) {
      // −∇V0 with V0 = ½ k (|s|ε − s_t)², |s|ε = √(s² + ε²) a smooth |s| (ε = 0.2 s0): pushes |s|
      // up past s0, out along the singular direction, and does not flip at s = 0 (a path through
      // the singularity would otherwise get a torque step there).
      const double s = r.factor, eps = 0.2 * r.threshold, a = std::sqrt(s * s + eps * eps);
      const double target = r.threshold * (1.0 + cfg_.type1_exit_margin);
      if (std::abs(s) >= target) continue;
      qdd0 -= weight[i] * cfg_.type1_gain * (a - target) * (s / a) * r.grad;
    } else {
      // Type 2: the singularity model's null motion (PUMA: joint 4; generic: along the region's v).
      Type2Servo servo;
      servo.gain = cfg_.type2_gain;
      servo.bounded = handling_.bounded_type2;
      servo.max_rate = cfg_.type2_max_rate;
      servo.max_acceleration = cfg_.type2_max_acceleration;
      type2NullAcceleration(ms, r, ref, servo, weight[i], qdd0);
    }
  }
}

void OperationalSpaceController::update(double t, const ModelState& measured, const RegionState& rs,
                                        const TaskReference& ref, VectorX& tau, ControllerStatus& status) {
  status = ControllerStatus{};
  tau.resize(n_);
  A_llt_.compute(measured.A);
  // The joint rate the law damps with: the arm observer's (joint_observer.hpp) or the sensor
  // chain's; the twist follows it.
  const bool own_rate = friction_.usesObservedRate(measured);
  if (own_rate) {
    ms_rate_ = measured;
    ms_rate_.qd = measured.qd_observed;
    ms_rate_.twist.noalias() = measured.J * ms_rate_.qd;
  }
  const ModelState& ms = own_rate ? ms_rate_ : measured;
  Ainv_Jt_ = A_llt_.solve(ms.J.transpose());
  Linv_.noalias() = ms.J * Ainv_Jt_;

  // Task error and F*.
  Vector6 e, ed;
  e.head<3>() = ref.p - ms.X_WE.p;
  const Eigen::Quaterniond R_actual(ms.X_WE.R);
  e.tail<3>() = quaternionLog(ref.R * R_actual.conjugate());
  ed.head<3>() = ref.v - ms.twist.head<3>();
  ed.tail<3>() = ref.w - ms.twist.tail<3>();

  // Paper, exit damping (§3.2): at a type-2 exit, and at a type-1 exit behind the trajectory (Case 1,
  // which the generator does not re-plan), re-introduce the error accumulated along the singular
  // direction gradually. After a re-planned type-1 exit (Case 2) that error is ~0 and the damping
  // changes nothing.
  Vector6 accel_offset = Vector6::Zero();
  if (handling_.exit_damping) {
    for (int i = 0; i < rs.count; ++i) {
      const Region& r = rs.regions[i];
      if (was_active_[i] && !r.active) {
        exit_time_ = t;
        exit_error_ = r.direction.dot(e) * r.direction;
        exit_rate_ = r.direction.dot(ed) * r.direction;
        Vector6 a_ref;
        a_ref << ref.a, ref.wd;
        exit_accel_ = r.direction.dot(a_ref) * r.direction;
      }
    }
    if (exit_time_ >= 0.0 && cfg_.exit_damping_time > 0.0) {
      // The reference is offset by o(τ) = β(τ) (E + V τ) along the singular direction, so the error
      // and its rate are continuous at the exit and fade back in over exit_damping_time.
      const double tau_x = t - exit_time_, x = tau_x / cfg_.exit_damping_time;
      if (x < 1.0) {
        // o(τ) = β(τ) g(τ), g = E + V τ + ½ A τ² (A: the reference's acceleration along the
        // direction at the exit, which the reduced law did not feed forward), so the error, its
        // rate and the feedforward acceleration along it are all continuous at the exit.
        const double Td = cfg_.exit_damping_time;
        const double beta = 1.0 - smoothstep(x), beta_dot = -smoothstepDerivative(x) / Td,
                     beta_ddot = -smoothstepSecondDerivative(x) / (Td * Td);
        const Vector6 g = exit_error_ + tau_x * exit_rate_ + 0.5 * tau_x * tau_x * exit_accel_;
        const Vector6 g_dot = exit_rate_ + tau_x * exit_accel_;
        e -= beta * g;
        ed -= beta_dot * g + beta * g_dot;
        accel_offset = beta_ddot * g + 2.0 * beta_dot * g_dot + beta * exit_accel_;
        status.exit_damping = true;
      } else {
        exit_time_ = -1.0;
      }
    }
  }
  // Blend, type 1: inside the region the singular direction is not tracked by either law, so its
  // error and rate are taken out of the feedback (the reference slides with the arm along it);
  // the exit re-plan then starts where the reference already is, and nothing snaps.
  // The projection is faded in over slide_ramp_time after the entry, so the entry is smooth too.
  if (handling_.slide) {
    for (int i = 0; i < rs.count; ++i) {
      const Region& r = rs.regions[i];
      if (r.type == 1 && r.active) {
        if (!was_active_[i]) entered_at_[i] = t;
        const double w = cfg_.slide_ramp_time > 0.0 ? smoothstep((t - entered_at_[i]) / cfg_.slide_ramp_time) : 1.0;
        e -= w * r.direction.dot(e) * r.direction;
        ed -= w * r.direction.dot(ed) * r.direction;
      }
    }
  }
  for (int i = 0; i < rs.count; ++i) was_active_[i] = rs.regions[i].active;

  Vector6 Fstar;
  Fstar.head<3>() = ref.a - accel_offset.head<3>() + cfg_.kv_position.cwiseProduct(ed.head<3>()) + cfg_.kp_position.cwiseProduct(e.head<3>());
  Fstar.tail<3>() =
      ref.wd - accel_offset.tail<3>() + cfg_.kv_orientation.cwiseProduct(ed.tail<3>()) + cfg_.kp_orientation.cwiseProduct(e.tail<3>());
  status.error = e;

  // Which directions are removed, and with what weight.
  std::array<double, kMaxRegions> weight{};
  Dirs removed(6, 0);
  int band = -1;
  double band_alpha = 0.0;
  if (usesRegions(cfg_.law)) {
    for (int i = 0; i < rs.count; ++i) {
      const Region& r = rs.regions[i];
      double alpha = r.active ? 1.0 : 0.0;
      bool in_band = false;
      if (handling_.band && r.active && cfg_.blend_width > 0.0) {
        const double inner = r.threshold * (1.0 - cfg_.blend_width);
        const double x = (std::abs(r.factor) - inner) / (r.threshold - inner);
        alpha = 1.0 - smoothstep(x);
        if (alpha < 1.0 && alpha > band_alpha) {
          band_alpha = alpha;
          band = i;
        }
        in_band = alpha < 1.0;
      }
      weight[i] = alpha;
      if (r.active && !in_band && removed.cols() < 5) {
        removed.conservativeResize(6, removed.cols() + 1);
        removed.col(removed.cols() - 1) = r.direction;
      }
    }
  }
  nullAcceleration(ms, rs, ref, weight, qdd0_);
  law(ms, removed, Fstar, qdd0_, tau);
  status.removed_directions = static_cast<int>(removed.cols());
  if (band >= 0 && band_alpha > 0.0 && removed.cols() < 5) {
    removed.conservativeResize(6, removed.cols() + 1);
    removed.col(removed.cols() - 1) = rs.regions[band].direction;
    law(ms, removed, Fstar, qdd0_, tau_b_);
    tau = (1.0 - band_alpha) * tau + band_alpha * tau_b_;
    status.blend = band_alpha;
  }

  friction_.compensate(t, ms, A_llt_, tau);
  if (!tau.allFinite()) {
    tau = ms.g - cfg_.hold_damping * ms.qd;
    status.held = true;
  }
  if (cfg_.torque_limit_fraction > 0.0) {
    for (int i = 0; i < n_; ++i) {
      const double lim = cfg_.torque_limit_fraction * model_.bodies[i].effort;
      if (lim > 0.0 && std::abs(tau[i]) > lim) {
        tau[i] = std::copysign(lim, tau[i]);
        ++status.clamped;
      }
    }
  }
}

}  // namespace singularis
