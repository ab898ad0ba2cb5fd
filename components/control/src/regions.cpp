#include "singularis/control/regions.hpp"

#include <algorithm>
#include <cmath>

namespace singularis {
namespace {

Matrix3d frameWithXAxis(const Vector3d& x_in) {
  const Vector3d x = x_in.normalized();
  const Vector3d helper = std::abs(x.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d y = helper.cross(x).normalized();
  Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

bool activeWithHysteresis(double s, double s0, double h, bool was_active) {
  return std::abs(s) <= s0 || (was_active && h > 0.0 && std::abs(s) <= s0 * (1.0 + h));
}

}  // namespace

void wristCentreBlocks(const ModelState& ms, Matrix3d& J11, Matrix3d& J21, Vector3d& r) {
  r = ms.origin_W[5] - ms.X_WE.p;  // wrist centre (origin of joint 6's frame) from the controlled point
  Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  J11 = ms.J.block<3, 3>(0, 0) - S * ms.J.block<3, 3>(3, 0);  // v_wc = v_p + w x r
  J21 = ms.J.block<3, 3>(3, 0);
}

PumaSingularityModel::PumaSingularityModel(const PumaGeometry& geo, const RegionDetectorConfig& cfg, int dof)
    : geo_(geo), cfg_(cfg), dof_(dof) {}

void PumaSingularityModel::update(const ModelState& ms, RegionState& out) {
  const VectorX& q = ms.q;
  const PumaFactors f = pumaSingularityFactors(geo_, q);
  out.count = 3;
  const double S2 = std::sin(q[1]), S3 = std::sin(q[2]), C3 = std::cos(q[2]);
  const double S23 = std::sin(q[1] + q[2]), C23 = std::cos(q[1] + q[2]);

  Region& w = out.regions[0];
  w.kind = Region::Kind::Wrist;
  w.name = "wrist";
  w.type = 2;
  w.factor = f.wrist;
  w.threshold = cfg_.wrist;
  Vector3d x4 = ms.axis_W[3].cross(ms.axis_W[4]);
  if (x4.norm() < 1e-12) x4 = Vector3d::UnitX();  // cannot happen for the PUMA (z3 ⟂ z4)
  x4.normalize();
  // The row that vanishes at q5 = 0 (the left null vector of J there): the rotation about x4
  // coupled with the translation the arm joints must make to leave it unchanged, written for the
  // wrist centre and moved to the controlled point: u = (u_v, x4 + r × u_v).
  Matrix3d J11, J21;
  Vector3d r;
  wristCentreBlocks(ms, J11, J21, r);
  const Eigen::PartialPivLU<Matrix3d> lu(J11.transpose());
  Vector6 u;
  if (std::abs(J11.determinant()) > 1e-9) {
    const Vector3d u_v = -lu.solve(J21.transpose() * x4);
    u << u_v, x4 + r.cross(u_v);
  } else {
    u << Vector3d::Zero(), x4;  // elbow or shoulder singular too: the rotation alone
  }
  w.direction = u.normalized();
  w.R_WS = frameWithXAxis(x4);
  w.grad.setZero(dof_);
  w.grad[4] = std::cos(q[4]);
  w.null_motion.setZero(dof_);
  w.direction_rate.setZero();

  Region& e = out.regions[1];
  e.kind = Region::Kind::Elbow;
  e.name = "elbow";
  e.type = 1;
  e.factor = f.elbow;
  e.threshold = cfg_.elbow;
  Vector3d line = ms.origin_W[4] - ms.origin_W[1];
  if (line.norm() < 1e-12) line = Vector3d::UnitX();
  line.normalize();
  e.direction << line, Vector3d::Zero();
  e.R_WS = frameWithXAxis(line);
  e.grad.setZero(dof_);
  e.grad[2] = -geo_.d4 * S3 + geo_.a3 * C3;
  e.null_motion.setZero(dof_);
  e.direction_rate.setZero();

  Region& s = out.regions[2];
  s.kind = Region::Kind::Shoulder;
  s.name = "shoulder";
  s.type = 1;
  s.factor = f.shoulder;
  s.threshold = cfg_.shoulder;
  const Vector3d z1 = ms.axis_W[1].normalized();
  s.direction << z1, Vector3d::Zero();
  s.R_WS = frameWithXAxis(z1);
  s.grad.setZero(dof_);
  s.grad[1] = -geo_.a2 * S2 - geo_.a3 * S23 - geo_.d4 * C23;
  s.grad[2] = -geo_.a3 * S23 - geo_.d4 * C23;
  s.null_motion.setZero(dof_);
  s.direction_rate.setZero();
  if (cfg_.shoulder_type == 2 && dof_ == 6) {
    // Handled as type 2: the null motion of the reduced task (the joint motion v with P J v = 0, P
    // removing the direction u = z1: the right singular vector of (I − u uᵀ) J of the smallest
    // singular value) and the rate at which u turns along it: z1 is joint 2's axis, turned by joint
    // 1 only, so du/ds = (z0 × z1) v1. Fixed-size SVD: no allocation.
    s.type = 2;
    const Matrix6 M = (Matrix6::Identity() - s.direction * s.direction.transpose()) * ms.J;
    const Eigen::JacobiSVD<Matrix6> svd(M, Eigen::ComputeFullV);
    s.null_motion = svd.matrixV().col(5);
    s.direction_rate << ms.axis_W[0].normalized().cross(z1) * s.null_motion[0], Vector3d::Zero();
  }

  for (int i = 0; i < 3; ++i) {
    Region& r = out.regions[i];
    r.active = activeWithHysteresis(r.factor, r.threshold, cfg_.hysteresis, was_active_[i]);
    was_active_[i] = r.active;
  }
}

const char* singularityModelName(SingularityModelKind k) { return k == SingularityModelKind::Puma ? "puma" : "svd"; }

bool parseSingularityModel(const std::string& name, SingularityModelKind& k) {
  if (name == "puma") k = SingularityModelKind::Puma;
  else if (name == "svd") k = SingularityModelKind::Svd;
  else return false;
  return true;
}

void jacobianDerivative(const ModelState& ms, int i, Matrix6X& dJ) {
  const int n = static_cast<int>(ms.J.cols());
  dJ.setZero(6, n);
  const Vector3d zi = ms.axis_W[static_cast<size_t>(i)].normalized();
  const Vector3d Jvi = ms.J.block<3, 1>(0, i);
  for (int j = 0; j < n; ++j) {
    const Vector3d zj = ms.axis_W[static_cast<size_t>(j)].normalized();
    if (j >= i) {
      dJ.block<3, 1>(0, j) = zi.cross(Vector3d(ms.J.block<3, 1>(0, j)));
      dJ.block<3, 1>(3, j) = zi.cross(zj);
    } else {
      dJ.block<3, 1>(0, j) = zj.cross(Jvi);
    }
  }
}

SvdSingularityModel::SvdSingularityModel(const RegionDetectorConfig& cfg, int dof)
    : cfg_(cfg), dof_(dof), dJ_(Matrix6X::Zero(6, dof)) {}

void SvdSingularityModel::update(const ModelState& ms, RegionState& out) {
  svd_.compute(ms.J);
  out.count = 1;
  Region& r = out.regions[0];
  r.kind = Region::Kind::Generic;
  r.name = "svd";
  const int k = std::min(5, dof_ - 1);
  const double s0 = svd_.values[0], sk = svd_.values[k];
  r.factor = s0 > 0.0 ? sk / s0 : 0.0;
  r.threshold = cfg_.svd_threshold;
  r.direction = svd_.U.col(k);
  const Vector3d lin = r.direction.head<3>(), ang = r.direction.tail<3>();
  r.R_WS = frameWithXAxis(lin.norm() >= ang.norm() ? lin : ang);
  const auto& V = svd_.svd.matrixV();
  const auto vk = V.col(k);
  const auto v0 = V.col(0);
  const Vector6 uk = svd_.U.col(k), u0 = svd_.U.col(0);
  // Gradient of σk/σ0 and the derivative of J along v (for du/ds).
  r.grad.setZero(dof_);
  Matrix6X Jp = Matrix6X::Zero(6, dof_);
  for (int i = 0; i < dof_; ++i) {
    jacobianDerivative(ms, i, dJ_);
    const double dsk = uk.dot(dJ_ * vk), ds0 = u0.dot(dJ_ * v0);
    r.grad[i] = s0 > 0.0 ? (dsk * s0 - sk * ds0) / (s0 * s0) : 0.0;
    Jp += vk[i] * dJ_;
  }
  // du_k/ds = Σ_{j≠k} u_j (σk u_jᵀ J' v_k + σj u_kᵀ J' v_j) / (σk² − σj²).
  r.direction_rate.setZero();
  for (int j = 0; j < 6; ++j) {
    if (j == k) continue;
    const double sj = svd_.values[j], den = sk * sk - sj * sj;
    if (std::abs(den) < 1e-12) continue;
    double num = sk * svd_.U.col(j).dot(Jp * vk);
    if (j < dof_) num += sj * uk.dot(Jp * V.col(j));
    r.direction_rate += (num / den) * svd_.U.col(j);
  }
  r.null_motion = vk;
  r.active = activeWithHysteresis(r.factor, r.threshold, cfg_.hysteresis, was_active_);
  // The type: does the null joint motion change σ? Decided outside and held while inside.
  if (!r.active || !was_active_) {
    const double g = r.grad.norm();
    type_ = (g > 1e-12 && std::abs(r.grad.dot(vk)) >= cfg_.svd_type1_cosine * g) ? 1 : 2;
  }
  r.type = type_;
  was_active_ = r.active;
}

void type2NullAcceleration(const ModelState& ms, const Region& r, const TaskReference& ref, const Type2Servo& servo,
                           double weight, VectorX& qdd0) {
  const double k = servo.gain, kd = 2.0 * std::sqrt(k);
  auto drive = [&](double target, double rate_now, double fade) {  // the servo on one coordinate
    if (servo.bounded && servo.max_acceleration > 0.0) {
      // Ours (blend): the rate driven towards √k δ/2 within ±max_rate, the acceleration within
      // ±max_acceleration: continuous, and no thousand-rad/s² demand at the entry.
      const double rate = std::clamp(0.5 * std::sqrt(k) * fade * target, -servo.max_rate, servo.max_rate);
      return std::clamp(kd * (rate - rate_now), -servo.max_acceleration, servo.max_acceleration);
    }
    return fade * k * target - kd * rate_now;  // the paper's: critically damped, k δ − 2√k δ̇
  };
  if (r.kind == Region::Kind::Wrist && ms.q.size() == 6) {
    // PUMA: the rotation the wrist must supply for the desired motion, m = ω_d − J21 J11⁻¹ v_d; the
    // wrist can supply it when x4 (the singular rotation axis) is orthogonal to m: turn joint 4.
    Matrix3d J11, J21;
    Vector3d rw;
    wristCentreBlocks(ms, J11, J21, rw);
    const Eigen::PartialPivLU<Matrix3d> lu(J11);
    if (!(std::abs(lu.determinant()) > 1e-6)) return;
    const Vector3d v_wc = ref.v + ref.w.cross(rw);  // desired velocity of the wrist centre
    const Vector3d m = ref.w - J21 * lu.solve(v_wc);
    const Vector3d z3 = ms.axis_W[3].normalized();
    const Vector3d x4 = z3.cross(ms.axis_W[4]).normalized();
    Vector3d x4_goal = z3.cross(m);
    const double mag = x4_goal.norm();
    if (mag < 1e-9) return;
    x4_goal /= mag;
    double delta = std::atan2(x4.cross(x4_goal).dot(z3), x4.dot(x4_goal));
    if (delta > M_PI / 2) delta -= M_PI;  // x4 and −x4 are the same singular direction
    if (delta < -M_PI / 2) delta += M_PI;
    const double fade = mag / (mag + 0.01);  // no target when the motion is (nearly) still
    qdd0[3] += weight * drive(delta, ms.qd[3], fade);
  } else if (r.kind != Region::Kind::Wrist && r.null_motion.size() == qdd0.size() && r.null_motion.squaredNorm() > 0.0) {
    // Generic (and the PUMA shoulder handled as type 2): along v, u(s) ≈ u + s du/ds; uᵀ ẋ_d = 0 at s* = −(uᵀ ẋ_d) / ((du/ds)ᵀ ẋ_d).
    Vector6 xd;
    xd << ref.v, ref.w;
    const double speed = xd.norm(), slope = r.direction_rate.dot(xd);
    if (speed < 1e-9 || std::abs(slope) < 1e-9 * speed) return;
    const double target = std::clamp(-r.direction.dot(xd) / slope, -0.5, 0.5);
    const double fade = speed / (speed + 0.01);
    qdd0 += (weight * drive(target, r.null_motion.dot(ms.qd), fade)) * r.null_motion;
  }
}

std::unique_ptr<SingularityModel> makeSingularityModel(const Model& model, const RegionDetectorConfig& cfg) {
  if (cfg.model == SingularityModelKind::Svd) return std::make_unique<SvdSingularityModel>(cfg, model.dof());
  try {
    const PumaGeometry geo = pumaGeometryFromModel(model);
    return std::make_unique<PumaSingularityModel>(geo, cfg, model.dof());
  } catch (const ModelError& e) {
    throw ModelError(std::string("the PUMA singularity model does not fit this robot (") + e.what() +
                     "); name the generic one (model=\"svd\")");
  }
}

}  // namespace singularis
