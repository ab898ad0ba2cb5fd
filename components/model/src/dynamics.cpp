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

// J̇q̇ of the point p_F on frame `frame` from a velocity-only forwardPass already in d.
Vector6 jdotFromPass(const Model& model, const Data& d, int frame, const Vector3d& p_F) {
  const Frame& f = model.frames[frame];
  Vector6 out = Vector6::Zero();
  if (f.body < 0) return out;
  const int k = f.body;
  const Vector3d r = f.X_BF * p_F;
  const Vector3d a_B = d.vd[k] + d.wd[k].cross(r) + d.w[k].cross(d.w[k].cross(r));
  out.head<3>() = d.X_WB[k].R * a_B;
  out.tail<3>() = d.X_WB[k].R * d.wd[k];
  return out;
}

// Gravity torques from the composite masses and first moments that massMatrix leaves in d.mc,
// d.hc (subtree of body i, about the world origin, W frame).
void gravityFromComposites(const Model& model, Data& d, VectorX& g) {
  const int n = model.dof();
  const Vector3d& g_W = model.gravity_W;
  for (int i = 0; i < n; ++i) {
    // Gravity wrench of subtree i about the world origin: f = m g, n_O = h × g; its generalized
    // force on joint i is z_i·n_O + m_i·f; the holding torque is its opposite.
    const Vector3d z = d.X_WB[i].R * model.bodies[i].axis;
    const Vector3d m = d.X_WB[i].p.cross(z);
    g[i] = -(z.dot(d.hc[i].cross(g_W)) + d.mc[i] * m.dot(g_W));
  }
}

// X <- L^-1 X and X <- L^-T X for the lower-triangular L (n x n) of a Cholesky factor, with X
// (n x 6) held as its transpose Xt (6 x n): row i of X is column i of Xt, so each step is one
// 6-vector axpy (Eigen's triangular solve with a matrix right-hand side is far slower at n = 6).
void lowerSolve(const MatrixX& L, Matrix6X& Xt) {
  const int n = static_cast<int>(L.rows());
  for (int i = 0; i < n; ++i) {
    Vector6 s = Xt.col(i);
    for (int k = 0; k < i; ++k) s -= L(i, k) * Xt.col(k);
    Xt.col(i) = s * (1.0 / L(i, i));
  }
}
void lowerTransposeSolve(const MatrixX& L, Matrix6X& Xt) {
  const int n = static_cast<int>(L.rows());
  for (int i = n - 1; i >= 0; --i) {
    Vector6 s = Xt.col(i);
    for (int k = i + 1; k < n; ++k) s -= L(k, i) * Xt.col(k);
    Xt.col(i) = s * (1.0 / L(i, i));
  }
}

// Λ = (Λ⁻¹)⁻¹ for SPD Λ⁻¹ by Cholesky Λ⁻¹ = M Mᵀ, Λ = M⁻ᵀ M⁻¹. False if a pivot is below
// rel_tol times the largest diagonal entry (singular to working precision).
bool spdInverse6(const Matrix6& S, Matrix6& S_inv, double rel_tol) {
  Matrix6 M = Matrix6::Zero();
  const double dmax = S.diagonal().cwiseAbs().maxCoeff();
  if (!(dmax > 0.0)) return false;
  for (int j = 0; j < 6; ++j) {
    double djj = S(j, j);
    for (int k = 0; k < j; ++k) djj -= M(j, k) * M(j, k);
    if (!(djj > rel_tol * dmax)) return false;
    const double mjj = std::sqrt(djj), inv = 1.0 / mjj;
    M(j, j) = mjj;
    for (int i = j + 1; i < 6; ++i) {
      double t = S(i, j);
      for (int k = 0; k < j; ++k) t -= M(i, k) * M(j, k);
      M(i, j) = t * inv;
    }
  }
  // M⁻¹ (lower triangular), column by column.
  Matrix6 Mi = Matrix6::Zero();
  for (int j = 0; j < 6; ++j) {
    Mi(j, j) = 1.0 / M(j, j);
    for (int i = j + 1; i < 6; ++i) {
      double t = 0.0;
      for (int k = j; k < i; ++k) t -= M(i, k) * Mi(k, j);
      Mi(i, j) = t / M(i, i);
    }
  }
  S_inv.noalias() = Mi.transpose() * Mi;
  return true;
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

namespace {

// X_PB of every body: R_PJ Rot(axis, q). For the z axis (every joint of a DH-style URDF) by
// columns, R_PJ Rz(q) = [c r0 + s r1, c r1 - s r0, r2]: no 3x3 product.
void jointTransforms(const Model& model, Data& d, const VectorX& q) {
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    Matrix3d& R = d.X_PB[i].R;
    if (b.axis.x() == 0.0 && b.axis.y() == 0.0 && b.axis.z() == 1.0) {
      const double s = std::sin(q[i]), c = std::cos(q[i]);
      R.col(0) = c * b.X_PJ.R.col(0) + s * b.X_PJ.R.col(1);
      R.col(1) = c * b.X_PJ.R.col(1) - s * b.X_PJ.R.col(0);
      R.col(2) = b.X_PJ.R.col(2);
    } else {
      R.noalias() = b.X_PJ.R * axisRotation(b.axis, q[i]);
    }
    d.X_PB[i].p = b.X_PJ.p;
  }
}

// What the Newton-Euler passes need: X_PB for q. Reuses the cache if it holds q; otherwise
// computes X_PB only and marks the cache invalid (X_WB was not updated).
void localKinematics(const Model& model, Data& d, const VectorX& q) {
  if (d.kin_valid && sameVector(q, d.kin_q)) return;
  jointTransforms(model, d, q);
  d.kin_valid = false;
}

}  // namespace

void forwardKinematics(const Model& model, Data& d, const VectorX& q) {
  if (d.kin_valid && sameVector(q, d.kin_q)) return;
  jointTransforms(model, d, q);
  d.X_WB[0] = d.X_PB[0];
  for (int i = 1; i < model.dof(); ++i) {
    d.X_WB[i].R.noalias() = d.X_WB[i - 1].R * d.X_PB[i].R;
    d.X_WB[i].p.noalias() = d.X_WB[i - 1].R * d.X_PB[i].p;
    d.X_WB[i].p += d.X_WB[i - 1].p;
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
  if (model.frames[frame].body < 0) return Vector6::Zero();
  forwardPass(model, d, &qd, nullptr, Vector3d::Zero());
  return jdotFromPass(model, d, frame, p_F);
}

void massMatrix(const Model& model, Data& d, const VectorX& q) {
  forwardKinematics(model, d, q);
  const int n = model.dof();
  // Spatial inertia of every body about the world origin, W frame; the composite of a subtree is
  // then a plain sum (no transforms in the backward sweep).
  for (int i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    const Pose& X = d.X_WB[i];
    const Vector3d c_W = X * b.com;
    d.mc[i] = b.mass;
    d.hc[i] = b.mass * c_W;
    const Matrix3d RI = X.R * b.inertia_com;
    d.Ic[i].noalias() = RI * X.R.transpose();
    d.Ic[i] += b.mass * skewSquare(c_W);
  }
  for (int i = n - 1; i > 0; --i) {
    d.mc[i - 1] += d.mc[i];
    d.hc[i - 1] += d.hc[i];
    d.Ic[i - 1] += d.Ic[i];
  }
  // Joint axes as Plücker lines in W: direction z_j, moment m_j = p_j × z_j (the velocity of the
  // world origin for a unit rate about axis j).
  std::array<Vector3d, kMaxDof> z, m;
  for (int j = 0; j < n; ++j) {
    z[j] = d.X_WB[j].R * model.bodies[j].axis;
    m[j] = d.X_WB[j].p.cross(z[j]);
  }
  // A(j, i) = S_jᵀ Ic_i S_i for j <= i: the momentum (f, n_O) of composite i moving at unit rate
  // about axis i, projected on axis j.
  for (int i = 0; i < n; ++i) {
    const Vector3d f = d.mc[i] * m[i] + z[i].cross(d.hc[i]);
    const Vector3d nO = d.Ic[i] * z[i] + d.hc[i].cross(m[i]);
    d.A(i, i) = z[i].dot(nO) + m[i].dot(f) + model.bodies[i].motor.armature();
    for (int j = 0; j < i; ++j) d.A(j, i) = d.A(i, j) = z[j].dot(nO) + m[j].dot(f);
  }
}

void inverseDynamics(const Model& model, Data& d, const VectorX& q, const VectorX& qd, const VectorX& qdd,
                     VectorX& tau, bool with_gravity) {
  localKinematics(model, d, q);
  tau.resize(model.dof());
  const Vector3d base_acc = with_gravity ? Vector3d(-model.gravity_W) : Vector3d::Zero();
  forwardPass(model, d, &qd, &qdd, base_acc);
  backwardPass(model, d, &qdd, tau);
}

void nonlinearEffects(const Model& model, Data& d, const VectorX& q, const VectorX& qd) {
  localKinematics(model, d, q);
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

namespace {

// From d.J and d.A: the Cholesky factor of A, Λ⁻¹, Λ, and Xt = J A⁻¹ (6 x n); d.Ainv_Jt = Xtᵀ.
// A = L Lᵀ; W = L⁻¹ Jᵀ; Λ⁻¹ = Wᵀ W; A⁻¹ Jᵀ = L⁻ᵀ W, in transposed (6 x n) storage.
bool lambdaFromJA(Data& d, Matrix6X& Xt) {
  d.A_llt.compute(d.A);
  if (d.A_llt.info() != Eigen::Success) return false;
  const MatrixX& L = d.A_llt.matrixLLT();
  Xt = d.J;
  lowerSolve(L, Xt);
  d.Lambda_inv.noalias() = Xt * Xt.transpose();
  lowerTransposeSolve(L, Xt);
  d.Ainv_Jt = Xt.transpose();
  if (spdInverse6(d.Lambda_inv, d.Lambda, 1e-14)) return d.Lambda.allFinite();
  // Singular to working precision: keep the LDLT result for callers that look anyway.
  d.Lambda_inv_ldlt.compute(d.Lambda_inv);
  d.Lambda = d.Lambda_inv_ldlt.solve(Matrix6::Identity());
  return false;
}

}  // namespace

bool operationalSpaceInertia(const Model& model, Data& d, const VectorX& q, int frame, const Vector3d& p_F) {
  pointJacobian(model, d, q, frame, p_F, d.J);
  massMatrix(model, d, q);
  Matrix6X Xt(6, model.dof());
  return lambdaFromJA(d, Xt);
}

bool updateOperationalSpace(const Model& model, Data& d, const VectorX& q, const VectorX& qd, int frame,
                            const Vector3d& p_F) {
  const int n = model.dof();
  forwardKinematics(model, d, q);
  pointJacobian(model, d, q, frame, p_F, d.J);
  // One velocity-only Newton-Euler pass gives both J̇q̇ and b(q, q̇).
  forwardPass(model, d, &qd, nullptr, Vector3d::Zero());
  d.Jdot_qd = jdotFromPass(model, d, frame, p_F);
  d.b.resize(n);
  backwardPass(model, d, nullptr, d.b);
  // The composite-rigid-body pass gives A and, from its composite first moments, g(q).
  massMatrix(model, d, q);
  d.g.resize(n);
  gravityFromComposites(model, d, d.g);
  d.dyn_q = q;
  d.dyn_qd = qd;
  d.dyn_valid = true;

  Matrix6X Xt(6, n);  // J A⁻¹
  const bool ok = lambdaFromJA(d, Xt);
  Matrix6X JbarT(6, n);  // J̄ᵀ = Λ J A⁻¹
  for (int j = 0; j < n; ++j) JbarT.col(j).noalias() = d.Lambda * Xt.col(j);
  d.Jbar = JbarT.transpose();
  d.N.resize(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) d.N(i, j) = (i == j ? 1.0 : 0.0) - JbarT.col(i).dot(d.J.col(j));
  d.mu.noalias() = JbarT * d.b;
  d.mu.noalias() -= d.Lambda * d.Jdot_qd;
  d.p.noalias() = JbarT * d.g;
  return ok;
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
