#include "singularis/control/trajectory.hpp"

#include <cmath>

namespace singularis {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {
Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
}  // namespace

Vector3d quaternionLog(const Quaterniond& q_in) {
  Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  const double angle = 2.0 * std::atan2(s, q.w());
  return q.vec() * (angle / s);
}

Quaterniond quaternionExp(const Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) return Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  const Vector3d axis = phi / angle;
  return Quaterniond(Eigen::AngleAxisd(angle, axis));
}

Matrix3d so3RightJacobian(const Vector3d& phi) {
  const double t = phi.norm();
  const Matrix3d S = skew(phi);
  if (t < 1e-6) return Matrix3d::Identity() - 0.5 * S + S * S / 6.0;
  return Matrix3d::Identity() - (1 - std::cos(t)) / (t * t) * S + (t - std::sin(t)) / (t * t * t) * S * S;
}

Matrix3d so3RightJacobianInverse(const Vector3d& phi) {
  const double t = phi.norm();
  const Matrix3d S = skew(phi);
  if (t < 1e-6) return Matrix3d::Identity() + 0.5 * S + S * S / 12.0;
  return Matrix3d::Identity() + 0.5 * S + (1.0 / (t * t) - (1 + std::cos(t)) / (2 * t * std::sin(t))) * S * S;
}

TaskTrajectory TaskTrajectory::fromRest(double t0, double duration, const Vector3d& p0, const Quaterniond& R0,
                                        const Vector3d& p1, const Quaterniond& R1) {
  TaskTrajectory tr;
  tr.t0_ = t0;
  tr.slerp_ = true;
  tr.pos_.plan(p0, Vector3d::Zero(), Vector3d::Zero(), p1, duration);
  Eigen::Matrix<double, 1, 1> zero, one;
  zero << 0.0;
  one << 1.0;
  tr.s_.plan(zero, zero, zero, one, duration);
  tr.R0_ = R0.normalized();
  tr.R1_ = R1.normalized();
  tr.p1_ = p1;
  tr.axis_angle_ = quaternionLog(tr.R0_.conjugate() * tr.R1_);
  return tr;
}

TaskTrajectory TaskTrajectory::fromState(double t0, double duration, const TaskReference& start, const Vector3d& p1,
                                         const Quaterniond& R1) {
  TaskTrajectory tr;
  tr.t0_ = t0;
  tr.slerp_ = false;
  tr.pos_.plan(start.p, start.v, start.a, p1, duration);
  tr.R0_ = start.R.normalized();
  tr.R1_ = R1.normalized();
  tr.p1_ = p1;
  const Vector3d phi0 = quaternionLog(tr.R1_.conjugate() * tr.R0_);
  const Vector3d w_body = tr.R0_.conjugate() * start.w;
  const Vector3d phid0 = so3RightJacobianInverse(phi0) * w_body;
  tr.phi_.plan(phi0, phid0, Vector3d::Zero(), Vector3d::Zero(), duration);
  return tr;
}

TaskReference TaskTrajectory::at(double t) const {
  TaskReference r;
  const double tau = t - t0_;
  pos_.eval(tau, r.p, r.v, r.a);
  if (slerp_) {
    Eigen::Matrix<double, 1, 1> s, sd, sdd;
    s_.eval(tau, s, sd, sdd);
    r.R = R0_ * quaternionExp(s[0] * axis_angle_);
    r.w = R0_ * (axis_angle_ * sd[0]);
    r.wd = R0_ * (axis_angle_ * sdd[0]);
  } else {
    Vector3d phi, phid, phidd;
    phi_.eval(tau, phi, phid, phidd);
    r.R = R1_ * quaternionExp(phi);
    const Matrix3d Jr = so3RightJacobian(phi);
    r.w = r.R * (Jr * phid);
    const double h = 1e-6;
    const Matrix3d Jr_dot = (so3RightJacobian(phi + h * phid) - so3RightJacobian(phi - h * phid)) / (2 * h);
    r.wd = r.R * (Jr_dot * phid + Jr * phidd);
  }
  return r;
}

}  // namespace singularis
