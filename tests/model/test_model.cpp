// Model library tests. Every number is checked against an independent truth: the Robotics
// Toolbox's printed values (reference sheet), an explicit standard-DH product written here,
// finite differences, a second dynamics algorithm, or a conservation law.
#include "singularis/model/dynamics.hpp"
#include "singularis/model/sensors.hpp"
#include "singularis/model/singularity.hpp"

#include "new_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

namespace singularis {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Model& puma() {
  static const Model model = buildModelFromUrdfFile(defaultUrdfPath());
  return model;
}

VectorX vec(std::initializer_list<double> v) {
  VectorX x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) x[i++] = e;
  return x;
}

VectorX qn() { return vec({0, kPi / 4, kPi, 0, kPi / 4, 0}); }

// Random poses inside the joint limits, away from them by 10 %.
std::vector<VectorX> randomPoses(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<VectorX> out;
  const Model& m = puma();
  for (int k = 0; k < count; ++k) {
    VectorX q(m.dof());
    for (int i = 0; i < m.dof(); ++i) {
      const double lo = m.bodies[i].lower, hi = m.bodies[i].upper, span = hi - lo;
      q[i] = std::uniform_real_distribution<double>(lo + 0.1 * span, hi - 0.1 * span)(rng);
    }
    out.push_back(q);
  }
  return out;
}

VectorX randomVector(int n, double scale, std::mt19937& rng) {
  VectorX v(n);
  for (int i = 0; i < n; ++i) v[i] = std::uniform_real_distribution<double>(-scale, scale)(rng);
  return v;
}

// ---- Independent standard-DH forward kinematics (reference sheet table, written out here) ----
struct Dh {
  double d, a, alpha;
};
const Dh kDh[6] = {{0, 0, kPi / 2}, {0, 0.4318, 0}, {0.15005, 0.0203, -kPi / 2},
                   {0.4318, 0, kPi / 2}, {0, 0, -kPi / 2}, {0, 0, 0}};

Eigen::Matrix4d dhTransform(double theta, const Dh& p) {
  Eigen::Matrix4d T;
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(p.alpha), sa = std::sin(p.alpha);
  T << ct, -st * ca, st * sa, p.a * ct, st, ct * ca, -ct * sa, p.a * st, 0, sa, ca, p.d, 0, 0, 0, 1;
  return T;
}

std::vector<Eigen::Matrix4d> dhFrames(const VectorX& q) {
  std::vector<Eigen::Matrix4d> T(7, Eigen::Matrix4d::Identity());
  for (int i = 0; i < 6; ++i) T[i + 1] = T[i] * dhTransform(q[i], kDh[i]);
  return T;
}

TEST(Urdf, ShippedPumaHasTheReferenceStructure) {
  const Model& m = puma();
  ASSERT_EQ(m.dof(), 6);
  EXPECT_EQ(m.base_link, "base_link");
  EXPECT_EQ(m.frames[m.tipFrame()].name, "flange");
  const double armature[6] = {0.7840, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941};
  const double effort[6] = {97.6, 186.4, 89.4, 24.2, 20.1, 21.3};
  const double lower[6] = {-160, -45, -225, -110, -100, -266}, upper[6] = {160, 225, 45, 170, 100, 266};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(m.bodies[i].motor.armature(), armature[i], 5e-5) << "joint " << i + 1;
    EXPECT_DOUBLE_EQ(m.bodies[i].effort, effort[i]);
    EXPECT_NEAR(m.bodies[i].lower, lower[i] * kPi / 180, 1e-12);
    EXPECT_NEAR(m.bodies[i].upper, upper[i] * kPi / 180, 1e-12);
  }
  EXPECT_DOUBLE_EQ(m.bodies[0].motor.gear_ratio, -62.6111);
  EXPECT_DOUBLE_EQ(m.bodies[3].motor.coulomb_negative, -16.9e-3);
}

TEST(Kinematics, EveryLinkFrameEqualsTheStandardDhFrames) {
  const Model& m = puma();
  Data d(m);
  for (const VectorX& q : randomPoses(50, 1)) {
    const auto T = dhFrames(q);
    for (int i = 1; i <= 6; ++i) {
      // DH frame i = frame of link i times the origin of joint i+1 (the flange joint for i = 6).
      const Pose X_WL = framePose(m, d, q, m.frameIndex("link" + std::to_string(i)));
      const Pose origin = i < 6 ? m.bodies[i].X_PJ : m.frames[m.frameIndex("flange")].X_BF;
      const Pose X_WDh = X_WL * origin;
      EXPECT_LT((X_WDh.R - T[i].topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
      EXPECT_LT((X_WDh.p - T[i].topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
    }
    const Pose X_WF = framePose(m, d, q, m.frameIndex("flange"));
    EXPECT_LT((X_WF.p - T[6].topRightCorner<3, 1>()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((X_WF.R - T[6].topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// ---- Toolbox values at qn (reference sheet, 4 decimals) ----
TEST(Toolbox, ValuesAtQn) {
  const Model& m = puma();
  Data d(m);
  const VectorX q = qn(), zero = VectorX::Zero(6), ones = VectorX::Ones(6);
  ASSERT_TRUE(updateOperationalSpace(m, d, q, zero, m.frameIndex("flange")));

  const double g_ref[6] = {0, 31.6399, 6.0351, 0, 0.0283, 0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(d.g[i], g_ref[i], 1e-4) << "gravity " << i;

  Eigen::Matrix<double, 6, 6> A_ref;
  A_ref << 3.6594, -0.4044, 0.1006, -0.0025, 0, 0, -0.4044, 4.4137, 0.3509, 0, 0.0024, 0, 0.1006, 0.3509, 0.9378, 0,
      0.0015, 0, -0.0025, 0, 0, 0.1925, 0, 0, 0, 0.0024, 0.0015, 0, 0.1713, 0, 0, 0, 0, 0, 0, 0.1941;
  EXPECT_LT((d.A - A_ref).cwiseAbs().maxCoeff(), 1e-4 * 0.5 + 1e-9) << d.A;

  const double lam_diag[6] = {17.2954, 12.1909, 13.3348, 0.1941, 0.1713, 0.5791};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(d.Lambda(i, i), lam_diag[i], 1e-4) << "Lambda diag " << i;
  EXPECT_NEAR(d.Lambda(0, 1), -2.7542, 1e-4);
  EXPECT_NEAR(d.Lambda(0, 2), -9.6233, 1e-4);
  EXPECT_NEAR(d.Lambda(1, 5), -0.9652, 1e-4);

  // rne(qn, qd = 1, qdd = 1) with friction: A qdd + b + g - tau_friction.
  VectorX tau(6), tau_f(6);
  inverseDynamics(m, d, q, ones, ones, tau);
  frictionTorque(m, ones, tau_f);
  const VectorX rne = tau - tau_f;
  const double rne_ref[6] = {32.4952, 60.867, 17.7436, 1.45452, 1.29911, 0.713781};
  const double rne_tol[6] = {1e-4, 1e-3, 1e-4, 1e-5, 1e-5, 1e-6};  // half a unit of the printed digit, rounded up
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(rne[i], rne_ref[i], rne_tol[i]) << "rne " << i;

  EXPECT_NEAR(std::abs(detJacobian(d.J)), 0.0786, 1e-4);
  const Pose X_WF = framePose(m, d, q, m.frameIndex("flange"));
  EXPECT_NEAR(X_WF.p.x(), 0.5963, 1e-4);
  EXPECT_NEAR(X_WF.p.y(), -0.15005, 1e-5);
  EXPECT_NEAR(X_WF.p.z(), -0.01435, 1e-5);
}

// ---- Jacobian and J̇q̇ against finite differences ----
Vector3d rotationLog(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(2);
  const double h = 1e-6;
  for (const VectorX& q : randomPoses(30, 3)) {
    for (const char* frame : {"flange", "link3", "link5"}) {
      const int f = m.frameIndex(frame);
      const Vector3d p_F = randomVector(3, 0.1, rng).head<3>();
      Matrix6X J;
      pointJacobian(m, d, q, f, p_F, J);
      for (int j = 0; j < 6; ++j) {
        VectorX qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Pose Xp = framePose(m, d, qp, f), Xm = framePose(m, d, qm, f);
        const Vector3d v = (Xp * p_F - Xm * p_F) / (2 * h);
        const Vector3d w = rotationLog(Xp.R * Xm.R.transpose()) / (2 * h);
        EXPECT_LT((J.block<3, 1>(0, j) - v).norm(), 1e-8) << frame << " column " << j;
        EXPECT_LT((J.block<3, 1>(3, j) - w).norm(), 1e-8) << frame << " column " << j;
      }
    }
  }
}

TEST(Kinematics, JdotQdotMatchesFiniteDifferences) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(4);
  const double h = 1e-6;
  for (const VectorX& q : randomPoses(30, 5)) {
    const VectorX qd = randomVector(6, 2.0, rng);
    const int f = m.frameIndex("flange");
    const Vector3d p_F(0.0, 0.02, 0.1);
    const Vector6 a = pointJdotQdot(m, d, q, qd, f, p_F);
    // d/dt (J(q(t)) qd) along q(t) = q + t qd.
    Matrix6X Jp, Jm;
    const VectorX qp = q + h * qd, qm = q - h * qd;
    pointJacobian(m, d, qp, f, p_F, Jp);
    pointJacobian(m, d, qm, f, p_F, Jm);
    const Vector6 fd = (Jp - Jm) * qd / (2 * h);
    EXPECT_LT((a - fd).norm(), 1e-6 * (1 + fd.norm())) << a.transpose() << "\n" << fd.transpose();
  }
}

// ---- Dynamics: two algorithms ----
// Second algorithm for A: sum over bodies of J_v^T m J_v + J_w^T I J_w (COM Jacobians), plus armature.
MatrixX massMatrixFromJacobians(const Model& m, Data& d, const VectorX& q) {
  MatrixX A = MatrixX::Zero(6, 6);
  for (int k = 0; k < m.dof(); ++k) {
    const Body& b = m.bodies[k];
    const int f = m.frameIndex(b.link_name);
    Matrix6X J;
    pointJacobian(m, d, q, f, b.com, J);
    const Matrix3d R = framePose(m, d, q, f).R;
    const Matrix3d I_W = R * b.inertia_com * R.transpose();
    A += b.mass * J.topRows<3>().transpose() * J.topRows<3>() + J.bottomRows<3>().transpose() * I_W * J.bottomRows<3>();
  }
  for (int i = 0; i < m.dof(); ++i) A(i, i) += m.bodies[i].motor.armature();
  return A;
}

// Second algorithm for b: Christoffel symbols from central differences of A.
VectorX coriolisFromChristoffel(const Model& m, Data& d, const VectorX& q, const VectorX& qd) {
  const int n = m.dof();
  const double h = 1e-6;
  std::vector<MatrixX> dA(n);
  for (int k = 0; k < n; ++k) {
    VectorX qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    dA[k] = (massMatrixFromJacobians(m, d, qp) - massMatrixFromJacobians(m, d, qm)) / (2 * h);
  }
  VectorX b = VectorX::Zero(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) b[i] += 0.5 * (dA[k](i, j) + dA[j](i, k) - dA[i](j, k)) * qd[j] * qd[k];
  return b;
}

// Second algorithm for g: the gradient of the potential energy, by central differences.
VectorX gravityFromPotential(const Model& m, Data& d, const VectorX& q) {
  VectorX g(m.dof());
  const double h = 1e-6;
  for (int k = 0; k < m.dof(); ++k) {
    VectorX qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    g[k] = (potentialEnergy(m, d, qp) - potentialEnergy(m, d, qm)) / (2 * h);
  }
  return g;
}

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefiniteAndEqualsTheJacobianSum) {
  const Model& m = puma();
  Data d(m);
  for (const VectorX& q : randomPoses(50, 6)) {
    massMatrix(m, d, q);
    const MatrixX A = d.A;
    EXPECT_LT((A - A.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    const Eigen::MatrixXd Ad = A;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Ad);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.1);
    EXPECT_LT((A - massMatrixFromJacobians(m, d, q)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Dynamics, InverseDynamicsEqualsCrbaPlusChristoffelPlusPotentialGradient) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(7);
  for (const VectorX& q : randomPoses(15, 8)) {
    const VectorX qd = randomVector(6, 2.0, rng), qdd = randomVector(6, 3.0, rng);
    VectorX tau(6);
    inverseDynamics(m, d, q, qd, qdd, tau);
    const VectorX second = massMatrixFromJacobians(m, d, q) * qdd + coriolisFromChristoffel(m, d, q, qd) +
                           gravityFromPotential(m, d, q);
    EXPECT_LT((tau - second).cwiseAbs().maxCoeff(), 1e-6) << tau.transpose() << "\n" << second.transpose();
    // And the split used by the controllers: CRBA A q̈ + b + g.
    massMatrix(m, d, q);
    nonlinearEffects(m, d, q, qd);
    EXPECT_LT((tau - (d.A * qdd + d.b + d.g)).cwiseAbs().maxCoeff(), 1e-11);
  }
}

TEST(Dynamics, ForwardDynamicsInvertsInverseDynamics) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(9);
  for (const VectorX& q : randomPoses(20, 10)) {
    const VectorX qd = randomVector(6, 2.0, rng), qdd = randomVector(6, 3.0, rng);
    VectorX tau(6), tau_f(6), qdd2(6);
    inverseDynamics(m, d, q, qd, qdd, tau);
    frictionTorque(m, qd, tau_f);
    forwardDynamics(m, d, q, qd, tau - tau_f, qdd2, true);
    EXPECT_LT((qdd2 - qdd).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(Dynamics, FrictionFollowsTheToolboxFormula) {
  const Model& m = puma();
  VectorX qd = vec({0.5, -0.5, 0.0, 2.0, -2.0, 1.0}), tf(6);
  frictionTorque(m, qd, tf);
  // joint 1: -|G| (B |G| qd + Tc+) with G = -62.6111, B = 1.48e-3, Tc+ = 0.395
  EXPECT_NEAR(tf[0], -62.6111 * (1.48e-3 * 62.6111 * 0.5 + 0.395), 1e-12);
  EXPECT_NEAR(tf[1], -107.815 * (0.817e-3 * 107.815 * -0.5 - 0.071), 1e-12);
  EXPECT_EQ(tf[2], 0.0);
  EXPECT_NEAR(tf[4], -71.923 * (82.6e-6 * 71.923 * -2.0 - 14.5e-3), 1e-12);
}

TEST(Dynamics, LinkOneMassAndTransverseInertiaDoNotChangeAnyTorque) {
  // The shipped URDF gives link 1 a mass of 1 kg and Ixx = Izz = 0.2 where the toolbox has 0
  // (see the URDF comment); the toolbox's own parameters must give the same A, b and g. They are
  // not a physical body (mass 0 with Iyy = 0.35: the URDF loader refuses them), so they are set on
  // a copy of the model. Link 1's principal axis y1 is its joint axis a: the shipped inertia is
  // 0.2 1 + 0.15 a a^T about the centre of mass (at the origin), the toolbox's 0.35 a a^T.
  Model toolbox = puma();
  Body& link1 = toolbox.bodies[0];
  const Eigen::Vector3d a = link1.axis;
  ASSERT_DOUBLE_EQ(link1.mass, 1.0);
  ASSERT_LT(link1.com.norm(), 1e-15);
  ASSERT_LT((link1.inertia_com - (0.2 * Eigen::Matrix3d::Identity() + 0.15 * a * a.transpose())).norm(), 1e-15);
  link1.mass = 0.0;
  link1.inertia_com = 0.35 * a * a.transpose();
  Data d1(puma()), d2(toolbox);
  std::mt19937 rng(11);
  for (const VectorX& q : randomPoses(20, 12)) {
    const VectorX qd = randomVector(6, 2.0, rng);
    massMatrix(puma(), d1, q);
    massMatrix(toolbox, d2, q);
    nonlinearEffects(puma(), d1, q, qd);
    nonlinearEffects(toolbox, d2, q, qd);
    EXPECT_LT((d1.A - d2.A).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((d1.b - d2.b).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((d1.g - d2.g).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// ---- Singularity factors ----
TEST(Singularity, DetJacobianEqualsTheProductOfTheFactors) {
  const Model& m = puma();
  Data d(m);
  const PumaGeometry geo = pumaGeometryFromModel(m);
  EXPECT_DOUBLE_EQ(geo.a2, 0.4318);
  EXPECT_DOUBLE_EQ(geo.a3, 0.0203);
  EXPECT_DOUBLE_EQ(geo.d4, 0.4318);
  for (const VectorX& q : randomPoses(200, 13)) {
    Matrix6X J;
    pointJacobian(m, d, q, m.frameIndex("flange"), Vector3d::Zero(), J);
    const double det = detJacobian(J);
    const PumaFactors f = pumaSingularityFactors(geo, q);
    EXPECT_NEAR(det, pumaDetJacobian(geo, f), 1e-12);
  }
}

TEST(Singularity, EachFactorVanishesAtItsSingularityAndSoDoesTheSmallestSingularValue) {
  const Model& m = puma();
  Data d(m);
  const PumaGeometry geo = pumaGeometryFromModel(m);
  JacobianSvd svd;
  Matrix6X J;
  // Wrist: q5 = 0.
  VectorX q = qn();
  q[4] = 0;
  pointJacobian(m, d, q, m.frameIndex("flange"), Vector3d::Zero(), J);
  svd.compute(J);
  EXPECT_NEAR(pumaSingularityFactors(geo, q).wrist, 0.0, 1e-15);
  EXPECT_LT(svd.values[5], 1e-12);
  // Elbow: q3 = -90 deg + atan(a3/d4) (stretched) makes d4 C3 + a3 S3 = 0.
  q = qn();
  q[2] = -kPi / 2 + std::atan2(geo.a3, geo.d4);
  pointJacobian(m, d, q, m.frameIndex("flange"), Vector3d::Zero(), J);
  svd.compute(J);
  EXPECT_NEAR(pumaSingularityFactors(geo, q).elbow, 0.0, 1e-15);
  EXPECT_LT(svd.values[5], 1e-12);
  // The singular direction is a pure translation along the line from the shoulder (the base
  // origin) to the wrist centre, as the reference sheet and the paper (Fig. 6) say.
  const Pose X_WF = framePose(m, d, q, m.frameIndex("flange"));
  const Vector3d line = X_WF.p.normalized();
  EXPECT_LT(svd.U.col(5).tail<3>().norm(), 1e-9);
  EXPECT_GT(std::abs(svd.U.col(5).head<3>().dot(line)), 1.0 - 1e-9);
  // Shoulder: wrist centre on the cylinder of radius d3 about axis 1 (q2 solves the factor).
  q = qn();
  const double a = geo.a2 + geo.a3 * std::cos(q[2]) - geo.d4 * std::sin(q[2]);
  const double c = -(geo.a3 * std::sin(q[2]) + geo.d4 * std::cos(q[2]));
  q[1] = std::atan2(-a, c);  // a C2 + c S2 = 0
  pointJacobian(m, d, q, m.frameIndex("flange"), Vector3d::Zero(), J);
  svd.compute(J);
  EXPECT_NEAR(pumaSingularityFactors(geo, q).shoulder, 0.0, 1e-12);
  EXPECT_LT(svd.values[5], 1e-10);
  const Pose X = framePose(m, d, q, m.frameIndex("flange"));
  EXPECT_NEAR(std::hypot(X.p.x(), X.p.y()), 0.15005, 1e-9);
}

TEST(Singularity, SvdMatchesTheEigenvaluesOfJJt) {
  const Model& m = puma();
  Data d(m);
  JacobianSvd svd;
  for (const VectorX& q : randomPoses(30, 14)) {
    Matrix6X J;
    pointJacobian(m, d, q, m.frameIndex("flange"), Vector3d::Zero(), J);
    svd.compute(J);
    Eigen::SelfAdjointEigenSolver<Matrix6> es(J * J.transpose());
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(svd.values[i], std::sqrt(std::max(0.0, es.eigenvalues()[5 - i])), 1e-10);
    EXPECT_NEAR(std::abs(detJacobian(J)), svd.values.prod(), 1e-10);
  }
}

// ---- Operational space ----
TEST(OperationalSpace, LambdaJbarNullSpaceMuAndPMatchExplicitFormulas) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(15);
  for (const VectorX& q : randomPoses(30, 16)) {
    const VectorX qd = randomVector(6, 1.5, rng);
    ASSERT_TRUE(updateOperationalSpace(m, d, q, qd, m.frameIndex("flange")));
    const Eigen::MatrixXd A = d.A, J = d.J;
    const Eigen::MatrixXd Ainv = A.fullPivLu().inverse();
    const Eigen::MatrixXd Lambda = (J * Ainv * J.transpose()).fullPivLu().inverse();
    const double scale = Lambda.cwiseAbs().maxCoeff();
    EXPECT_LT((Eigen::MatrixXd(d.Lambda) - Lambda).cwiseAbs().maxCoeff(), 1e-9 * scale);
    const Eigen::MatrixXd Jbar = Ainv * J.transpose() * Lambda;
    EXPECT_LT((Eigen::MatrixXd(d.Jbar) - Jbar).cwiseAbs().maxCoeff(), 1e-8 * (1 + Jbar.cwiseAbs().maxCoeff()));
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(6, 6) - Jbar * J;
    EXPECT_LT((Eigen::MatrixXd(d.N) - N).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((J * Eigen::MatrixXd(d.N)).cwiseAbs().maxCoeff(), 1e-8);  // N annihilates the task
    const Eigen::VectorXd mu = Jbar.transpose() * Eigen::VectorXd(d.b) - Lambda * Eigen::VectorXd(d.Jdot_qd);
    const Eigen::VectorXd p = Jbar.transpose() * Eigen::VectorXd(d.g);
    EXPECT_LT((Eigen::VectorXd(d.mu) - mu).cwiseAbs().maxCoeff(), 1e-8 * (1 + mu.cwiseAbs().maxCoeff()));
    EXPECT_LT((Eigen::VectorXd(d.p) - p).cwiseAbs().maxCoeff(), 1e-8 * (1 + p.cwiseAbs().maxCoeff()));
  }
}

TEST(OperationalSpace, ReportsASingularJacobian) {
  const Model& m = puma();
  Data d(m);
  VectorX q = qn();
  q[4] = 0.0;  // wrist singular
  EXPECT_FALSE(updateOperationalSpace(m, d, q, VectorX::Zero(6), m.frameIndex("flange")));
}

// ---- Conservation: the passive, frictionless arm integrated with RK4 keeps its energy ----
TEST(Dynamics, PassiveArmConservesEnergyUnderRk4) {
  const Model& m = puma();
  Data d(m);
  VectorX q = vec({0.3, 0.5, -0.4, 0.8, 0.9, -0.2}), qd = vec({0.5, -0.3, 0.6, 1.0, -1.0, 2.0});
  const VectorX zero = VectorX::Zero(6);
  const double E0 = kineticEnergy(m, d, q, qd) + potentialEnergy(m, d, q);
  const double h = 1e-4;
  VectorX k1q, k1v(6), k2q, k2v(6), k3q, k3v(6), k4q, k4v(6);
  double worst = 0.0;
  for (int step = 0; step < 20000; ++step) {  // 2 s
    k1q = qd;
    forwardDynamics(m, d, q, qd, zero, k1v);
    k2q = qd + 0.5 * h * k1v;
    forwardDynamics(m, d, q + 0.5 * h * k1q, k2q, zero, k2v);
    k3q = qd + 0.5 * h * k2v;
    forwardDynamics(m, d, q + 0.5 * h * k2q, k3q, zero, k3v);
    k4q = qd + h * k3v;
    forwardDynamics(m, d, q + h * k3q, k4q, zero, k4v);
    q += h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    const double E = kineticEnergy(m, d, q, qd) + potentialEnergy(m, d, q);
    worst = std::max(worst, std::abs(E - E0));
  }
  // Relative to the energy scale of the motion (E0 alone depends on the potential's zero).
  const double scale = kineticEnergy(m, d, vec({0.3, 0.5, -0.4, 0.8, 0.9, -0.2}), vec({0.5, -0.3, 0.6, 1.0, -1.0, 2.0})) +
                       std::abs(E0);
  EXPECT_LT(worst / scale, 1e-6) << "E0 = " << E0 << ", worst |E - E0| = " << worst;
}

// ---- Real-time discipline: nothing touches the heap after construction ----

TEST(RealTime, NoAlgorithmAllocatesAfterConstruction) {
  const Model& m = puma();
  Data d(m);
  JacobianSvd svd;
  const VectorX q = qn(), qd = VectorX::Constant(6, 0.3), qdd = VectorX::Constant(6, 0.1);
  VectorX tau(6), qdd_out(6), tau_f(6);
  Matrix6X J(6, 6);
  const int flange = m.frameIndex("flange");
  const long before = testing::newCalls();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 3; ++k) {
    VectorX qk = q;
    qk[0] += 0.01 * k;  // defeat the kinematics cache
    updateOperationalSpace(m, d, qk, qd, flange);
    inverseDynamics(m, d, qk, qd, qdd, tau);
    forwardDynamics(m, d, qk, qd, tau, qdd_out, true);
    frictionTorque(m, qd, tau_f);
    pointJacobian(m, d, qk, flange, Vector3d(0, 0, 0.1), J);
    svd.compute(J);
    (void)detJacobian(J);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(testing::newCalls() - before, 0);
}

// ---- Sensors and payloads ----
TEST(Sensors, EncodersRoundToTheJointSideResolution) {
  const Model& m = puma();
  const VectorX q = vec({0.1234567, -0.7654321, 1.0, 2.0, -0.3, 0.05});
  VectorX qm(6);
  quantizeEncoders(m, 4000.0, q, qm);
  for (int i = 0; i < 6; ++i) {
    const double res = 2 * kPi / (4000.0 * std::abs(m.bodies[i].motor.gear_ratio));
    EXPECT_LE(std::abs(qm[i] - q[i]), 0.5 * res + 1e-15) << i;
    EXPECT_NEAR(std::remainder(qm[i], res), 0.0, 1e-12) << i;  // on the grid
  }
  quantizeEncoders(m, 0.0, q, qm);
  EXPECT_EQ((qm - q).norm(), 0.0);
}

TEST(Sensors, APayloadAddsItsPointMassToTheMassMatrix) {
  Model loaded = puma();
  const Vector3d p_F(0.0, 0.0, 0.1);
  addPointMass(loaded, loaded.frameIndex("flange"), 0.5, p_F);
  Data d0(puma()), d1(loaded);
  const VectorX q = vec({0.3, 0.6, -2.5, 0.4, 0.7, -0.2});
  massMatrix(puma(), d0, q);
  massMatrix(loaded, d1, q);
  Matrix6X J;
  pointJacobian(puma(), d0, q, puma().frameIndex("flange"), p_F, J);
  const MatrixX expected = d0.A + 0.5 * J.topRows<3>().transpose() * J.topRows<3>();
  EXPECT_LT((d1.A - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(addPointMass(loaded, loaded.frameIndex("base_link"), 1.0, p_F), ModelError);
}

// ---- Bad input ----
std::string chain(const std::string& joints_and_links) {
  return "<robot name='r'><link name='base'/>" + joints_and_links + "</robot>";
}

const char* kLink = "<link name='%s'><inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>";

std::string link(const std::string& name) {
  char buf[512];
  std::snprintf(buf, sizeof buf, kLink, name.c_str());
  return buf;
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child) {
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
         "'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>";
}

void expectModelError(const std::string& xml, const std::string& needle) {
  try {
    buildModelFromUrdfString(xml, "bad.urdf");
    ADD_FAILURE() << "accepted: " << xml;
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "message must be one line";
  }
}

TEST(BadInput, RefusedWithAMessageNamingTheCause) {
  expectModelError("<robot name='r'><link name='a'>", "bad.urdf:1: malformed XML");
  expectModelError("<notarobot/>", "root element must be <robot>");
  expectModelError(chain(link("l1") + link("l2") + joint("j1", "revolute", "base", "l1") +
                         joint("j2", "revolute", "base", "l2")),
                   "link 'base' has 2 child joints (j1, j2): not a serial chain");
  expectModelError(chain(link("l1") + joint("slide", "prismatic", "base", "l1")), "joint 'slide': type 'prismatic' is not supported");
  expectModelError(chain(link("l1") + joint("j1", "revolute", "base", "l1") +
                         "<transmission name='t'><joint name='j1'/><actuator name='m'>\n"
                         "<drake:gear_ratio value='abc'/></actuator></transmission>"),
                   "bad.urdf:2: <drake:gear_ratio> attribute 'value': expected a finite number, got 'abc'");
  expectModelError(chain(link("l1") + joint("j1", "revolute", "base", "nowhere")), "invalid URDF");
  EXPECT_THROW(buildModelFromUrdfFile("/nonexistent/robot.urdf"), ModelError);
  try {
    puma().frameIndex("tool0");
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame named 'tool0'"), std::string::npos);
  }
}

TEST(Generic, AnySerialChainWithFixedJointsIsFolded) {
  // A two-link arm with a fixed tool link: the tool's mass is lumped into link 2.
  const std::string xml = chain(link("l1") + link("l2") + link("tool") +
                                "<joint name='j1' type='continuous'><parent link='base'/><child link='l1'/><axis xyz='0 1 0'/></joint>"
                                "<joint name='j2' type='revolute'><parent link='l1'/><child link='l2'/><origin xyz='1 0 0'/><axis xyz='0 1 0'/>"
                                "<limit lower='-3' upper='3' effort='10' velocity='1'/></joint>"
                                "<joint name='t' type='fixed'><parent link='l2'/><child link='tool'/><origin xyz='0.5 0 0'/></joint>");
  const Model m = buildModelFromUrdfString(xml);
  ASSERT_EQ(m.dof(), 2);
  EXPECT_DOUBLE_EQ(m.bodies[1].mass, 2.0);
  EXPECT_NEAR(m.bodies[1].com.x(), 0.25, 1e-15);
  Data d(m);
  const Pose X = framePose(m, d, vec({0.0, 0.0}), m.frameIndex("tool"));
  EXPECT_NEAR(X.p.x(), 1.5, 1e-15);
  // Mass matrix against the Jacobian sum here too (generic code, not PUMA-specific).
  const VectorX q = vec({0.4, -0.7});
  massMatrix(m, d, q);
  MatrixX A2 = MatrixX::Zero(2, 2);
  for (int k = 0; k < 2; ++k) {
    Matrix6X J;
    pointJacobian(m, d, q, m.frameIndex(m.bodies[k].link_name), m.bodies[k].com, J);
    const Matrix3d R = framePose(m, d, q, m.frameIndex(m.bodies[k].link_name)).R;
    A2 += m.bodies[k].mass * J.topRows<3>().transpose() * J.topRows<3>() +
          J.bottomRows<3>().transpose() * R * m.bodies[k].inertia_com * R.transpose() * J.bottomRows<3>();
  }
  EXPECT_LT((d.A - A2).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace singularis

namespace singularis {
namespace {

// A device, a directory or an oversized file is refused by name before it is read: /dev/zero
// would otherwise be read until memory runs out.
TEST(Urdf, DevicesAndDirectoriesAreRefusedBeforeReading) {
  for (const char* path : {"/dev/zero", "/dev/null", "/tmp"}) {
    try {
      buildModelFromUrdfFile(path);
      ADD_FAILURE() << path << " was accepted as a URDF file";
    } catch (const ModelError& e) {
      EXPECT_EQ(std::string(e.what()), std::string(path) + ": not a regular file (a URDF file was expected)");
    }
  }
  EXPECT_EQ(fileRefusal(defaultUrdfPath(), 10, "a URDF file").find(defaultUrdfPath() + ": "), 0u);
  EXPECT_NE(fileRefusal(defaultUrdfPath(), 10, "a URDF file").find("more than the 10 a URDF file may have"),
            std::string::npos);
  EXPECT_EQ(fileRefusal(defaultUrdfPath(), 1u << 20, "a URDF file"), "");
}

}  // namespace
}  // namespace singularis
