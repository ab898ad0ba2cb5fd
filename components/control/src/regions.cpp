#include "singularis/control/regions.hpp"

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

PumaRegionDetector::PumaRegionDetector(const PumaGeometry& geo, const RegionDetectorConfig& cfg, int dof)
    : geo_(geo), cfg_(cfg), dof_(dof) {}

void PumaRegionDetector::update(const ModelState& ms, RegionState& out) {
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

  for (int i = 0; i < 3; ++i) {
    Region& r = out.regions[i];
    r.active = activeWithHysteresis(r.factor, r.threshold, cfg_.hysteresis, was_active_[i]);
    was_active_[i] = r.active;
  }
}

SvdRegionDetector::SvdRegionDetector(const RegionDetectorConfig& cfg, int dof) : cfg_(cfg), dof_(dof) {}

void SvdRegionDetector::update(const ModelState& ms, RegionState& out) {
  svd_.compute(ms.J);
  out.count = 1;
  Region& r = out.regions[0];
  r.kind = Region::Kind::Generic;
  r.name = "svd";
  r.type = cfg_.svd_type;
  const int k = std::min(5, dof_ - 1);
  r.factor = svd_.values[0] > 0.0 ? svd_.values[k] / svd_.values[0] : 0.0;
  r.threshold = cfg_.svd_threshold;
  r.direction = svd_.U.col(k);
  const Vector3d lin = r.direction.head<3>(), ang = r.direction.tail<3>();
  r.R_WS = frameWithXAxis(lin.norm() >= ang.norm() ? lin : ang);
  r.grad.setZero(dof_);
  r.active = activeWithHysteresis(r.factor, r.threshold, cfg_.hysteresis, was_active_);
  was_active_ = r.active;
}

std::unique_ptr<RegionDetector> makeRegionDetector(const Model& model, const RegionDetectorConfig& cfg) {
  try {
    const PumaGeometry geo = pumaGeometryFromModel(model);
    return std::make_unique<PumaRegionDetector>(geo, cfg, model.dof());
  } catch (const ModelError&) {
    return std::make_unique<SvdRegionDetector>(cfg, model.dof());
  }
}

}  // namespace singularis
