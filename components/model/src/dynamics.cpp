#include "singularis/model/dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace singularis {
namespace {

// Rotation about a unit axis by angle q (Rodrigues), with the common z-axis case written out.
inline Matrix3d axisRotation(const Vector3d& a, double q) {
  const double s = std::sin(q), c = std::cos(q);
  Matrix3d R;
  if (a.x() == 0.0 && a.y() == 0.0 && a.z() == 1.0) {
    R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    return R;
  }
  const double v = 1.0 - c;
  R << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return R;
}

inline Matrix3d skewSquare(const Vector3d& x) { return x.squaredNorm() * Matrix3d::Identity() - x * x.transpose(); }

inline bool sameVector(const VectorX& a, const VectorX& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return false;
  return true;
}

// Newton-Euler forward pass: body velocities and accelerations (body frames). The base
// accelerates by base_acc (= -gravity to include gravity). qd or qdd may be null (zero).
void forwardPass(const Model& model, Data& d, const VectorX* qd, const VectorX* qdd, const Vector3d& base_acc) {
  const int n = model.dof();
  Vector3d w_p = Vector3d::Zero(), wd_p = Vector3d::Zero(), vd_p = base_acc;
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    const Matrix3d& R = d.X_PB[i].R;
    const Vector3d& p = d.X_PB[i].p;
    const Vector3d wp = R.transpose() * w_p;
    const double qdi = qd ? (*qd)[i] : 0.0;
    const double qddi = qdd ? (*qdd)[i] : 0.0;
    d.w[i] = wp + b.axis * qdi;
    d.wd[i] = R.transpose() * wd_p + wp.cross(b.axis * qdi) + b.axis * qddi;
    d.vd[i] = R.transpose() * (vd_p + wd_p.cross(p) + w_p.cross(w_p.cross(p)));
    w_p = d.w[i];
    wd_p = d.wd[i];
    vd_p = d.vd[i];
  }
}

// Newton-Euler backward pass after forwardPass: joint torques (armature times qdd added).
void backwardPass(const Model& model, Data& d, const VectorX* qdd, VectorX& tau) {
  const int n = model.dof();
  Vector3d f_c = Vector3d::Zero(), n_c = Vector3d::Zero();  // force/moment from the child, child frame
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = model.bodies[i];
    const Vector3d vdc = d.vd[i] + d.wd[i].cross(b.com) + d.w[i].cross(d.w[i].cross(b.com));
    const Vector3d F = b.mass * vdc;
    const Vector3d Nm = b.inertia_com * d.wd[i] + d.w[i].cross(b.inertia_com * d.w[i]);
    Vector3d f = F, nn = Nm + b.com.cross(F);
    if (i + 1 < n) {
      const Matrix3d& Rc = d.X_PB[i + 1].R;
      const Vector3d fc = Rc * f_c;
      f += fc;
      nn += Rc * n_c + d.X_PB[i + 1].p.cross(fc);
    }
    f_c = f;
    n_c = nn;
    tau[i] = b.axis.dot(nn) + (qdd ? b.motor.armature() * (*qdd)[i] : 0.0);
  }
}

}  // namespace

Data::Data(const Model& model)
    : nv(model.dof()),
      kin_q(VectorX::Zero(model.dof())),
      dyn_q(VectorX::Zero(model.dof())),
      dyn_qd(VectorX::Zero(model.dof())),
      A(MatrixX::Zero(model.dof(), model.dof())),
      A_llt(model.dof()),
      b(VectorX::Zero(model.dof())),
      g(VectorX::Zero(model.dof())),
      tau_tmp(VectorX::Zero(model.dof())),
      J(Matrix6X::Zero(6, model.dof())),
      Jdot_qd(Vector6::Zero()),
      Lambda_inv(Matrix6::Zero()),
      Lambda(Matrix6::Zero()),
      Lambda_inv_ldlt(6),
      Ainv_Jt(MatrixX6::Zero(model.dof(), 6)),
      Jbar(MatrixX6::Zero(model.dof(), 6)),
      N(MatrixX::Identity(model.dof(), model.dof())),
      mu(Vector6::Zero()),
      p(Vector6::Zero()) {
  if (model.dof() > kMaxDof) throw std::invalid_argument("model has more joints than kMaxDof");
}

void checkJointVector(const Model& model, const VectorX& v, const char* what) {
  if (v.size() != model.dof())
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(model.dof()) + " values, got " +
                                std::to_string(v.size()));
}

void forwardKinematics(const Model& model, Data& d, const VectorX& q) {
  if (d.kin_valid && sameVector(q, d.kin_q)) return;
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    d.X_PB[i].R = b.X_PJ.R * axisRotation(b.axis, q[i]);
    d.X_PB[i].p = b.X_PJ.p;
    d.X_WB[i] = i == 0 ? d.X_PB[0] : d.X_WB[i - 1] * d.X_PB[i];
  }
  d.kin_q = q;
  d.kin_valid = true;
}

Pose framePose(const Model& model, Data& d, const VectorX& q, int frame) {
  forwardKinematics(model, d, q);
  const Frame& f = model.frames[frame];
  return f.body < 0 ? f.X_BF : d.X_WB[f.body] * f.X_BF;
}

void pointJacobian(const Model& model, Data& d, const VectorX& q, int frame, const Vector3d& p_F, Matrix6X& J) {
  forwardKinematics(model, d, q);
  const Frame& f = model.frames[frame];
  const int n = model.dof();
  J.setZero(6, n);
  if (f.body < 0) return;
  const Vector3d p_W = d.X_WB[f.body] * (f.X_BF * p_F);
  for (int j = 0; j <= f.body; ++j) {
    const Vector3d z = d.X_WB[j].R * model.bodies[j].axis;
    J.block<3, 1>(0, j) = z.cross(p_W - d.X_WB[j].p);
    J.block<3, 1>(3, j) = z;
  }
}

Vector6 pointJdotQdot(const Model& model, Data& d, const VectorX& q, const VectorX& qd, int frame,
                      const Vector3d& p_F) {
  forwardKinematics(model, d, q);
  const Frame& f = model.frames[frame];
  Vector6 out = Vector6::Zero();
  if (f.body < 0) return out;
  forwardPass(model, d, &qd, nullptr, Vector3d::Zero());
  const int k = f.body;
  const Vector3d r = f.X_BF * p_F;
  const Vector3d a_B = d.vd[k] + d.wd[k].cross(r) + d.w[k].cross(d.w[k].cross(r));
  out.head<3>() = d.X_WB[k].R * a_B;
  out.tail<3>() = d.X_WB[k].R * d.wd[k];
  return out;
}

void massMatrix(const Model& model, Data& d, const VectorX& q) {
  forwardKinematics(model, d, q);
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    d.mc[i] = b.mass;
    d.hc[i] = b.mass * b.com;
    d.Ic[i] = b.inertia_com + b.mass * skewSquare(b.com);
  }
  for (int i = n - 1; i > 0; --i) {  // composite inertia of the subtree, moved to the parent
    const Matrix3d& R = d.X_PB[i].R;
    const Vector3d& p = d.X_PB[i].p;
    const Vector3d h = R * d.hc[i];
    const double m = d.mc[i];
    d.Ic[i - 1] += R * d.Ic[i] * R.transpose() + m * skewSquare(p) + 2.0 * p.dot(h) * Matrix3d::Identity() -
                   p * h.transpose() - h * p.transpose();
    d.hc[i - 1] += h + m * p;
    d.mc[i - 1] += m;
  }
  for (int i = 0; i < n; ++i) {
    const Vector3d& a = model.bodies[i].axis;
    Vector3d nn = d.Ic[i] * a;
    Vector3d f = -d.hc[i].cross(a);
    d.A(i, i) = a.dot(nn) + model.bodies[i].motor.armature();
    for (int j = i - 1; j >= 0; --j) {
      const Matrix3d& R = d.X_PB[j + 1].R;
      f = R * f;
      nn = R * nn + d.X_PB[j + 1].p.cross(f);
      d.A(j, i) = d.A(i, j) = model.bodies[j].axis.dot(nn);
    }
  }
}

void inverseDynamics(const Model& model, Data& d, const VectorX& q, const VectorX& qd, const VectorX& qdd,
                     VectorX& tau, bool with_gravity) {
  forwardKinematics(model, d, q);
  tau.resize(model.dof());
  const Vector3d base_acc = with_gravity ? Vector3d(-model.gravity_W) : Vector3d::Zero();
  forwardPass(model, d, &qd, &qdd, base_acc);
  backwardPass(model, d, &qdd, tau);
}

void nonlinearEffects(const Model& model, Data& d, const VectorX& q, const VectorX& qd) {
  forwardKinematics(model, d, q);
  d.b.resize(model.dof());
  d.g.resize(model.dof());
  forwardPass(model, d, &qd, nullptr, Vector3d::Zero());
  backwardPass(model, d, nullptr, d.b);
  forwardPass(model, d, nullptr, nullptr, -model.gravity_W);
  backwardPass(model, d, nullptr, d.g);
}

void frictionTorque(const Model& model, const VectorX& qd, VectorX& tau_f) {
  const int n = model.dof();
  tau_f.resize(n);
  for (int i = 0; i < n; ++i) {
    const Motor& m = model.bodies[i].motor;
    const double G = std::abs(m.gear_ratio);
    double t = m.viscous * G * qd[i];
    if (qd[i] > 0.0)
      t += m.coulomb_positive;
    else if (qd[i] < 0.0)
      t += m.coulomb_negative;
    tau_f[i] = -G * t;
  }
}

void forwardDynamics(const Model& model, Data& d, const VectorX& q, const VectorX& qd, const VectorX& tau,
                     VectorX& qdd, bool with_friction) {
  massMatrix(model, d, q);
  d.A_llt.compute(d.A);
  nonlinearEffects(model, d, q, qd);
  d.tau_tmp = tau - d.b - d.g;
  if (with_friction) {
    VectorX tf(model.dof());
    frictionTorque(model, qd, tf);
    d.tau_tmp += tf;
  }
  qdd = d.A_llt.solve(d.tau_tmp);
  d.dyn_q = q;
  d.dyn_qd = qd;
  d.dyn_valid = true;
}

bool updateOperationalSpace(const Model& model, Data& d, const VectorX& q, const VectorX& qd, int frame,
                            const Vector3d& p_F) {
  forwardKinematics(model, d, q);
  pointJacobian(model, d, q, frame, p_F, d.J);
  d.Jdot_qd = pointJdotQdot(model, d, q, qd, frame, p_F);
  massMatrix(model, d, q);
  d.A_llt.compute(d.A);
  nonlinearEffects(model, d, q, qd);
  d.dyn_q = q;
  d.dyn_qd = qd;
  d.dyn_valid = true;

  const int n = model.dof();
  d.Ainv_Jt = d.A_llt.solve(d.J.transpose());
  d.Lambda_inv.noalias() = d.J * d.Ainv_Jt;
  d.Lambda_inv_ldlt.compute(d.Lambda_inv);
  d.Lambda = d.Lambda_inv_ldlt.solve(Matrix6::Identity());
  d.Jbar.noalias() = d.Ainv_Jt * d.Lambda;
  d.N.setIdentity(n, n);
  d.N.noalias() -= d.Jbar * d.J;
  d.mu.noalias() = d.Jbar.transpose() * d.b;
  d.mu.noalias() -= d.Lambda * d.Jdot_qd;
  d.p.noalias() = d.Jbar.transpose() * d.g;

  const auto D = d.Lambda_inv_ldlt.vectorD();
  const double dmax = D.cwiseAbs().maxCoeff();
  const double dmin = D.cwiseAbs().minCoeff();
  return d.Lambda_inv_ldlt.info() == Eigen::Success && dmax > 0.0 && dmin > 1e-14 * dmax &&
         d.Lambda.allFinite();
}

double kineticEnergy(const Model& model, Data& d, const VectorX& q, const VectorX& qd) {
  massMatrix(model, d, q);
  return 0.5 * qd.dot(d.A * qd);
}

double potentialEnergy(const Model& model, Data& d, const VectorX& q) {
  forwardKinematics(model, d, q);
  double V = 0.0;
  for (int i = 0; i < model.dof(); ++i) {
    const Body& b = model.bodies[i];
    V -= b.mass * model.gravity_W.dot(d.X_WB[i] * b.com);
  }
  return V;
}

}  // namespace singularis
