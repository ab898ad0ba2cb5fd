// Tests of the pure control library: trajectories, regions, the reduced task, the laws, the
// re-planner, scenarios and metrics. Truths: finite differences, explicit formulas written here
// (Khatib's form of the law), synthetic signals with known answers.
#include "singularis/control/controller.hpp"
#include "singularis/control/generator.hpp"
#include "singularis/control/metrics.hpp"
#include "singularis/control/regions.hpp"
#include "singularis/control/scenario.hpp"
#include "singularis/control/trajectory.hpp"
#include "singularis/control/tuning.hpp"
#include "singularis/model/singularity.hpp"

#include "puma_fixture.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace singularis {
namespace {

constexpr double kPi = 3.14159265358979323846;

using test::puma;

VectorX vec(std::initializer_list<double> v) {
  VectorX x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) x[i++] = e;
  return x;
}

ModelState stateAt(const VectorX& q, const VectorX& qd) { return test::pumaStateAt(q, qd); }

int rank(const Eigen::MatrixXd& M, double tol = 1e-9) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  int r = 0;
  for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i) r += svd.singularValues()[i] > tol * svd.singularValues()[0];
  return r;
}

// ---- Trajectories ----
TEST(Trajectory, RestToRestQuinticHasZeroVelocityAndAccelerationAtBothEnds) {
  const Vector3d p0(0.1, 0.2, 0.3), p1(0.4, -0.1, 0.5);
  const Eigen::Quaterniond R0(Eigen::AngleAxisd(0.3, Vector3d::UnitZ())), R1(Eigen::AngleAxisd(1.1, Vector3d(1, 1, 0).normalized()));
  const TaskTrajectory tr = TaskTrajectory::fromRest(2.0, 3.0, p0, R0, p1, R1);
  for (double t : {2.0, 5.0, 7.0}) {
    const TaskReference r = tr.at(t);
    EXPECT_LT(r.v.norm(), 1e-12);
    EXPECT_LT(r.a.norm(), 1e-9);
    EXPECT_LT(r.w.norm(), 1e-12);
  }
  EXPECT_LT((tr.at(2.0).p - p0).norm(), 1e-15);
  EXPECT_LT((tr.at(5.0).p - p1).norm(), 1e-12);
  EXPECT_LT(tr.at(5.0).R.angularDistance(R1), 1e-12);
  // Midpoint of the quintic scaling is the midpoint of the path.
  EXPECT_LT((tr.at(3.5).p - 0.5 * (p0 + p1)).norm(), 1e-12);
}

TEST(Trajectory, DerivativesMatchFiniteDifferences) {
  TaskReference start;
  start.p = Vector3d(0.5, 0.1, 0.2);
  start.v = Vector3d(0.2, -0.1, 0.3);
  start.a = Vector3d(1.0, 0.5, -0.4);
  start.R = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vector3d(0, 1, 1).normalized()));
  start.w = Vector3d(0.3, -0.5, 0.2);
  const Eigen::Quaterniond R1(Eigen::AngleAxisd(-0.4, Vector3d::UnitX()));
  const TaskTrajectory moving = TaskTrajectory::fromState(1.0, 2.0, start, Vector3d(0.3, 0.3, 0.3), R1);
  const TaskTrajectory rest = TaskTrajectory::fromRest(1.0, 2.0, start.p, start.R, Vector3d(0.3, 0.3, 0.3), R1);
  const double h = 1e-5;
  for (const TaskTrajectory* tr : {&moving, &rest}) {
    for (double t : {1.3, 1.9, 2.6}) {
      const TaskReference a = tr->at(t - h), b = tr->at(t + h), c = tr->at(t);
      EXPECT_LT(((b.p - a.p) / (2 * h) - c.v).norm(), 1e-8);
      EXPECT_LT(((b.v - a.v) / (2 * h) - c.a).norm(), 1e-6);
      // Angular velocity in W: R(t+h) R(t-h)^T = exp(2h [w]).
      const Vector3d w_fd = quaternionLog(b.R * a.R.conjugate()) / (2 * h);
      EXPECT_LT((w_fd - c.w).norm(), 1e-7);
      EXPECT_LT(((b.w - a.w) / (2 * h) - c.wd).norm(), 1e-5);
    }
  }
}

TEST(Trajectory, ReplannedTrajectoryIsContinuousInPositionAndVelocity) {
  TaskReference start;
  start.p = Vector3d(0.8, -0.15, 0.0);
  start.v = Vector3d(-0.05, 0.01, 0.02);
  start.R = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vector3d::UnitY()));
  start.w = Vector3d(0.05, 0.1, -0.02);
  const TaskTrajectory tr = TaskTrajectory::fromState(0.4, 1.5, start, Vector3d(0.6, -0.1, 0.0), Eigen::Quaterniond::Identity());
  const TaskReference r = tr.at(0.4);
  EXPECT_LT((r.p - start.p).norm(), 1e-15);
  EXPECT_LT((r.v - start.v).norm(), 1e-15);
  EXPECT_LT(r.R.angularDistance(start.R), 1e-12);
  EXPECT_LT((r.w - start.w).norm(), 1e-12);
  const TaskReference end = tr.at(1.9);
  EXPECT_LT((end.p - Vector3d(0.6, -0.1, 0.0)).norm(), 1e-12);
  EXPECT_LT(end.v.norm(), 1e-12);
}

TEST(Trajectory, So3JacobiansAreInverses) {
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    Vector3d phi = Vector3d::Random() * 2.0;
    if (k == 0) phi = Vector3d(1e-8, 0, 0);
    EXPECT_LT((so3RightJacobian(phi) * so3RightJacobianInverse(phi) - Matrix3d::Identity()).norm(), 1e-9);
    // Jr maps φ̇ to the body angular velocity of exp(φ): check by finite differences.
    const Vector3d phid(0.3, -0.2, 0.5);
    const double h = 1e-6;
    const Eigen::Quaterniond a = quaternionExp(phi - h * phid), b = quaternionExp(phi + h * phid);
    const Vector3d w_body = quaternionLog(a.conjugate() * b) / (2 * h);
    EXPECT_LT((w_body - so3RightJacobian(phi) * phid).norm(), 1e-6);
  }
}

// ---- Regions: the removed row is the singular direction, the reduced Jacobian has full rank ----
struct SingularPose {
  const char* name;
  int region;
  VectorX q;
};

std::vector<SingularPose> singularPoses() {
  const PumaGeometry g = pumaGeometryFromModel(puma());
  VectorX wrist = vec({0.43, 0.95, -2.4, 0.3, 0.0, 0.2});
  VectorX elbow = vec({0.1, 0.3, -kPi / 2 + std::atan2(g.a3, g.d4), 0.4, -0.9, 0.1});
  VectorX shoulder = vec({0.0, 0.0, -3.1, 0.2, -0.5, 0.0});
  const double a = g.a2 + g.a3 * std::cos(shoulder[2]) - g.d4 * std::sin(shoulder[2]);
  const double c = -(g.a3 * std::sin(shoulder[2]) + g.d4 * std::cos(shoulder[2]));
  shoulder[1] = std::atan2(-a, c);
  return {{"wrist", 0, wrist}, {"elbow", 1, elbow}, {"shoulder", 2, shoulder}};
}

TEST(Regions, AtEachSingularityTheRemovedDirectionIsTheVanishingRowAndTheReducedTaskHasFullRank) {
  PumaSingularityModel det(pumaGeometryFromModel(puma()), RegionDetectorConfig{});
  for (const auto& sp : singularPoses()) {
    const ModelState ms = stateAt(sp.q, VectorX::Zero(6));
    RegionState rs;
    det.update(ms, rs);
    const Region& r = rs.regions[sp.region];
    EXPECT_TRUE(r.active) << sp.name;
    EXPECT_NEAR(r.factor, 0.0, 1e-12) << sp.name;
    EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
    const Eigen::MatrixXd J = ms.J;
    EXPECT_EQ(rank(J), 5) << sp.name;
    // u^T J = 0: the removed direction is the row that vanishes in the singular frame.
    EXPECT_LT((r.direction.transpose() * J).cwiseAbs().maxCoeff(), 1e-12) << sp.name;
    TaskDirections D(6, 1);
    D.col(0) = r.direction;
    ReducedTask rt;
    reducedTask(ms, D, rt);
    EXPECT_EQ(rt.rows, 5);
    EXPECT_EQ(rank(Eigen::MatrixXd(rt.Jr)), 5) << sp.name;
    EXPECT_LT((rt.P * r.direction).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((Eigen::MatrixXd(rt.P * rt.P.transpose()) - Eigen::MatrixXd::Identity(5, 5)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Regions, DirectionsAreThePhysicalOnes) {
  PumaSingularityModel det(pumaGeometryFromModel(puma()), RegionDetectorConfig{});
  const auto poses = singularPoses();
  // Elbow: a translation along the shoulder-to-wrist line.
  {
    const ModelState ms = stateAt(poses[1].q, VectorX::Zero(6));
    RegionState rs;
    det.update(ms, rs);
    const Vector6 u = rs.regions[1].direction;
    EXPECT_LT(u.tail<3>().norm(), 1e-12);
    EXPECT_NEAR(std::abs(u.head<3>().dot(ms.X_WE.p.normalized())), 1.0, 1e-12);
  }
  // Shoulder: a translation along the axis of joint 2.
  {
    const ModelState ms = stateAt(poses[2].q, VectorX::Zero(6));
    RegionState rs;
    det.update(ms, rs);
    const Vector6 u = rs.regions[2].direction;
    EXPECT_LT(u.tail<3>().norm(), 1e-12);
    EXPECT_NEAR(std::abs(u.head<3>().dot(ms.axis_W[1])), 1.0, 1e-12);
  }
  // Wrist: its rotation part is about x4 = z3 x z4 (the paper's "X axis of frame 4").
  {
    const ModelState ms = stateAt(poses[0].q, VectorX::Zero(6));
    RegionState rs;
    det.update(ms, rs);
    const Vector3d x4 = ms.axis_W[3].cross(ms.axis_W[4]).normalized();
    const Vector3d uw = rs.regions[0].direction.tail<3>();
    EXPECT_NEAR(std::abs(uw.normalized().dot(x4)), 1.0, 1e-12);
  }
}

TEST(Regions, ThresholdsAndHysteresis) {
  RegionDetectorConfig cfg;
  cfg.hysteresis = 0.5;
  PumaSingularityModel det(pumaGeometryFromModel(puma()), cfg);
  RegionState rs;
  auto wristAt = [&](double q5) {
    const ModelState ms = stateAt(vec({0.43, 0.95, -2.4, 0.3, q5, 0.2}), VectorX::Zero(6));
    det.update(ms, rs);
    return rs.regions[0].active;
  };
  EXPECT_FALSE(wristAt(std::asin(0.12)));
  EXPECT_TRUE(wristAt(std::asin(0.09)));
  EXPECT_TRUE(wristAt(std::asin(0.14)));   // inside the hysteresis band, was active
  EXPECT_FALSE(wristAt(std::asin(0.16)));  // beyond s0 (1 + h)
  EXPECT_FALSE(wristAt(std::asin(0.14)));  // band entered from outside: not active
}

TEST(Regions, GenericSvdDetectorFindsTheSameSingularDirection) {
  RegionDetectorConfig cfg;
  SvdSingularityModel svd(cfg, 6);
  PumaSingularityModel puma_det(pumaGeometryFromModel(puma()), cfg);
  const auto poses = singularPoses();
  for (int k : {1, 2}) {  // pure translations: the SVD's direction is the same unit vector
    const ModelState ms = stateAt(poses[k].q, VectorX::Zero(6));
    RegionState a, b;
    svd.update(ms, a);
    puma_det.update(ms, b);
    EXPECT_TRUE(a.regions[0].active);
    EXPECT_NEAR(std::abs(a.regions[0].direction.dot(b.regions[k].direction)), 1.0, 1e-9) << poses[k].name;
  }
}

// The generic (SVD) model's quantities against finite differences of the Jacobian and its SVD,
// at seeded random poses and near each PUMA singularity.
TEST(Regions, GenericModelGradientDirectionRateAndJacobianDerivativeMatchFiniteDifferences) {
  const Model& m = puma();
  Data d(m);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto stateAtQ = [&](const VectorX& q) {
    ModelState ms(6);
    computeModelState(m, d, q, VectorX::Zero(6), m.frameIndex("flange"), Vector3d::Zero(), ms);
    return ms;
  };
  std::vector<VectorX> poses;
  for (int k = 0; k < 10; ++k) poses.push_back(vec({U(rng), 0.5 + U(rng), -2.0 + U(rng), U(rng), 0.8 + 0.5 * U(rng), U(rng)}));
  for (const auto& sp : singularPoses()) {  // near (not at: σ is not differentiable at 0)
    VectorX q = sp.q;
    q[sp.region == 0 ? 4 : 2] += 0.03;
    poses.push_back(q);
  }
  const double h = 1e-6;
  for (const VectorX& q : poses) {
    const ModelState ms = stateAtQ(q);
    Matrix6X dJ;
    for (int i = 0; i < 6; ++i) {
      jacobianDerivative(ms, i, dJ);
      VectorX qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Matrix6X fd = (stateAtQ(qp).J - stateAtQ(qm).J) / (2 * h);
      EXPECT_LT((dJ - fd).cwiseAbs().maxCoeff(), 1e-7) << "joint " << i;
    }
    RegionDetectorConfig cfg;
    cfg.model = SingularityModelKind::Svd;
    SvdSingularityModel svd(cfg, 6);
    RegionState rs;
    svd.update(ms, rs);
    const Region r = rs.regions[0];
    for (int i = 0; i < 6; ++i) {
      VectorX qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      RegionState a, b;
      SvdSingularityModel(cfg, 6).update(stateAtQ(qp), a);
      SvdSingularityModel(cfg, 6).update(stateAtQ(qm), b);
      EXPECT_NEAR(r.grad[i], (a.regions[0].factor - b.regions[0].factor) / (2 * h), 1e-6) << "joint " << i;
    }
    // du/ds along v, against u at q ± h v (singular vectors up to sign: align with u first).
    RegionState a, b;
    SvdSingularityModel(cfg, 6).update(stateAtQ(q + h * r.null_motion), a);
    SvdSingularityModel(cfg, 6).update(stateAtQ(q - h * r.null_motion), b);
    const Vector6 up = a.regions[0].direction * (a.regions[0].direction.dot(r.direction) < 0 ? -1.0 : 1.0);
    const Vector6 um = b.regions[0].direction * (b.regions[0].direction.dot(r.direction) < 0 ? -1.0 : 1.0);
    EXPECT_LT((r.direction_rate - (up - um) / (2 * h)).cwiseAbs().maxCoeff(), 1e-5);
    // v is what the reduced task cannot see: J v = σ u.
    EXPECT_LT((ms.J * r.null_motion - r.factor * stateAtQ(q).J.jacobiSvd().singularValues()[0] * r.direction)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9);
  }
}

// The PUMA shoulder handled as type 2 (RegionDetectorConfig::shoulder_type = 2): its null motion is
// what the reduced task cannot see (P J v = 0, checked by the reduced task's own Jacobian), and the
// rate at which the singular direction turns along it matches a central difference of the
// direction at q ± h v; with the default it stays type 1 with no null motion of its own.
TEST(Regions, ThePumaShoulderAsTypeTwoHasTheReducedTasksNullMotionAndItsDirectionRate) {
  const VectorX q_s = singularPoses()[2].q;
  RegionDetectorConfig cfg;
  cfg.shoulder_type = 2;
  const PumaGeometry g = pumaGeometryFromModel(puma());
  for (double dq : {0.0, 0.01, -0.02}) {
    VectorX q = q_s;
    q[2] += dq;
    q[0] += 0.3 * dq;
    const ModelState ms = stateAt(q, VectorX::Zero(6));
    RegionState rs;
    PumaSingularityModel(g, cfg).update(ms, rs);
    const Region& r = rs.regions[2];
    EXPECT_EQ(r.type, 2);
    EXPECT_NEAR(r.null_motion.norm(), 1.0, 1e-12);
    TaskDirections D(6, 1);
    D.col(0) = r.direction;
    ReducedTask rt;
    reducedTask(ms, D, rt);
    EXPECT_LT((rt.Jr * r.null_motion).cwiseAbs().maxCoeff(), 1e-9) << dq;
    const double h = 1e-6;
    RegionState a, b;
    PumaSingularityModel(g, cfg).update(stateAt(q + h * r.null_motion, VectorX::Zero(6)), a);
    PumaSingularityModel(g, cfg).update(stateAt(q - h * r.null_motion, VectorX::Zero(6)), b);
    const Vector6 fd = (a.regions[2].direction - b.regions[2].direction) / (2 * h);
    EXPECT_LT((r.direction_rate - fd).cwiseAbs().maxCoeff(), 1e-7) << dq;
    EXPECT_GT(r.direction_rate.norm(), 1e-3) << dq;  // the null motion does turn it
    RegionState d;
    PumaSingularityModel(g, RegionDetectorConfig{}).update(ms, d);
    EXPECT_EQ(d.regions[2].type, 1);
    EXPECT_EQ(d.regions[2].null_motion.squaredNorm(), 0.0);
  }
}

// The paper's two readings of the type-1 exit: paper re-plans only ahead (Case 2; Case 1 is the
// exit damping's, §4.2), paper-replan at every type-1 exit (§3.2.1); both keep the exit damping.
TEST(Controller, ThePapersTwoReadingsDifferOnlyInTheCaseOneReplan) {
  ControllerConfig a, b;
  ASSERT_TRUE(parseController("paper", a));
  ASSERT_TRUE(parseController("paper-replan", b));
  EXPECT_EQ(a.law, ControlLaw::Paper);
  EXPECT_EQ(b.law, ControlLaw::Paper);
  EXPECT_TRUE(a.handling->exit_damping && b.handling->exit_damping);
  EXPECT_FALSE(a.handling->band || a.handling->slide || a.handling->bounded_type2 || a.handling->anchored_replan);
  EXPECT_FALSE(b.handling->band || b.handling->slide || b.handling->bounded_type2 || b.handling->anchored_replan);
  const ReplanConfig ra = replanConfigFor(a), rb = replanConfigFor(b);
  EXPECT_TRUE(ra.enabled && rb.enabled);
  EXPECT_TRUE(ra.only_when_ahead);
  EXPECT_FALSE(rb.only_when_ahead);
  EXPECT_EQ(ra.anchor, ReplanConfig::Anchor::Measured);
  EXPECT_EQ(rb.anchor, ReplanConfig::Anchor::Measured);
}

// --law-set's setter: each field by name, a value out of range and an unknown name refused.
TEST(Controller, ConstantsAreSetByNameAndBadOnesRefused) {
  ControllerConfig c;
  std::string err;
  EXPECT_TRUE(setControllerConstant(c, "type2_gain", 400.0, err));
  EXPECT_EQ(c.type2_gain, 400.0);
  EXPECT_TRUE(setControllerConstant(c, "exit_damping_time", 0.4, err));
  EXPECT_EQ(c.exit_damping_time, 0.4);
  EXPECT_TRUE(setControllerConstant(c, "dls_lambda_max2", 0.04, err));
  EXPECT_EQ(c.dls_lambda_max2, 0.04);
  EXPECT_FALSE(setControllerConstant(c, "blend_width", 1.5, err));
  EXPECT_NE(err.find("blend_width"), std::string::npos);
  EXPECT_EQ(c.blend_width, ControllerConfig{}.blend_width);
  EXPECT_FALSE(setControllerConstant(c, "type3_gain", 1.0, err));
  EXPECT_NE(err.find("type1_gain"), std::string::npos);  // lists the valid names
}

// The tuned constants (docs/tuning.md): every row names a shipped robot and a controller, and
// applying them sets exactly those fields; another robot keeps the defaults.
TEST(Tuning, EveryTunedConstantAppliesToItsRobotAndControllerOnly) {
  ASSERT_FALSE(tunedConstants().empty());
  auto fields = [](const ControllerConfig& c) {
    return std::vector<double>{c.type1_gain,   c.type1_exit_margin, c.type2_gain,   c.type2_max_rate,
                               c.type2_max_acceleration, c.exit_damping_time, c.dls_epsilon, c.dls_lambda_max2,
                               c.blend_width,  c.slide_ramp_time,   c.null_damping};
  };
  for (const TunedConstant& t : tunedConstants()) {
    EXPECT_TRUE(std::string(t.robot) == "puma560" || std::string(t.robot) == "ur5e") << t.robot;
    ControllerConfig c, expected;
    ASSERT_TRUE(parseController(t.controller, c)) << t.controller;
    expected = c;
    for (const TunedConstant& u : tunedConstants()) {
      if (std::string(u.robot) != t.robot || std::string(u.controller) != t.controller) continue;
      std::string err;
      ASSERT_TRUE(setControllerConstant(expected, u.name, u.value, err)) << err;
    }
    applyTunedConstants(t.robot, t.controller, c);
    EXPECT_EQ(fields(c), fields(expected)) << t.robot << " / " << t.controller;
    ControllerConfig other;
    ASSERT_TRUE(parseController(t.controller, other));
    applyTunedConstants("no-such-robot", t.controller, other);
    EXPECT_EQ(fields(other), fields(ControllerConfig{}));
  }
}

// The generic model decides the type numerically: at the PUMA's wrist singularity the null joint
// motion (q4 against q6) leaves σmin unchanged (type 2); at the elbow and shoulder it moves the arm
// out (type 1), as the analytic model says.
TEST(Regions, GenericModelDecidesTheTypeAsTheAnalyticOneDoes) {
  RegionDetectorConfig cfg;
  cfg.model = SingularityModelKind::Svd;
  for (const auto& sp : singularPoses()) {
    VectorX q = sp.q;
    q[sp.region == 0 ? 4 : 2] += 0.01;  // inside the region, not at the kink
    SvdSingularityModel svd(cfg, 6);
    RegionState rs;
    svd.update(stateAt(q, VectorX::Zero(6)), rs);
    EXPECT_TRUE(rs.regions[0].active) << sp.name;
    const Region& r = rs.regions[0];
    EXPECT_EQ(r.type, sp.region == 0 ? 2 : 1)
        << sp.name << ": |grad . v| / |grad| = " << std::abs(r.grad.dot(r.null_motion)) / r.grad.norm();
  }
}

// The PUMA model on a robot it does not fit is an error naming why, never a silent fallback.
TEST(Regions, ThePumaModelOnAnotherRobotIsAnError) {
  std::ifstream in(defaultUrdfPath());
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  // Joint 4's origin moved 5 cm along link 3's y: an offset wrist, as on a UR arm.
  const std::string from = "<origin xyz=\"0.0203 0 0.15005\" rpy=\"-1.5707963267948966 0 0\"/>";
  const auto at = urdf.find(from);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, from.size(), "<origin xyz=\"0.0203 0.05 0.15005\" rpy=\"-1.5707963267948966 0 0\"/>");
  const std::string path = ::testing::TempDir() + "/offset-wrist.urdf";
  std::ofstream(path) << urdf;
  const Model other = buildModelFromUrdfFile(path);
  RegionDetectorConfig cfg;
  try {
    makeSingularityModel(other, cfg);
    ADD_FAILURE() << "the PUMA model accepted an offset wrist";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("the PUMA singularity model does not fit this robot"), std::string::npos)
        << e.what();
  }
  cfg.model = SingularityModelKind::Svd;
  EXPECT_NO_THROW(makeSingularityModel(other, cfg));
  std::remove(path.c_str());
}

// ---- The reduced task and the law ----
TEST(ReducedTask, NullSpaceAnnihilatesTheReducedTaskAndLambdaIsTheExplicitInverse) {
  std::mt19937 rng(5);
  for (const auto& sp : singularPoses()) {
    VectorX q = sp.q;
    q[0] += 0.01;
    q[4] += sp.region == 0 ? 0.02 : 0.0;  // near, not at, the singularity
    const ModelState ms = stateAt(q, VectorX::Constant(6, 0.1));
    PumaSingularityModel det(pumaGeometryFromModel(puma()), RegionDetectorConfig{});
    RegionState rs;
    det.update(ms, rs);
    TaskDirections D(6, 1);
    D.col(0) = rs.regions[sp.region].direction;
    ReducedTask rt;
    reducedTask(ms, D, rt);
    const Eigen::MatrixXd Jr = rt.Jr, A = ms.A, N = rt.N_r;
    EXPECT_LT((Jr * N).cwiseAbs().maxCoeff(), 1e-9) << sp.name;
    const Eigen::MatrixXd Lambda = (Jr * A.inverse() * Jr.transpose()).inverse();
    EXPECT_LT((Eigen::MatrixXd(rt.Lambda_r) - Lambda).cwiseAbs().maxCoeff(), 1e-9 * Lambda.cwiseAbs().maxCoeff());
    // Dynamic consistency: N^T does not disturb the task (J̄ᵀ Nᵀ = 0).
    EXPECT_LT((Eigen::MatrixXd(rt.Jbar_r).transpose() * N.transpose()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(Controller, ReducedLawEqualsKhatibsFormWrittenOut) {
  // Γ = Jrᵀ (Λr P F* + μr + pr) + Nrᵀ Γ0,  μr = J̄rᵀ b − Λr P J̇q̇,  pr = J̄rᵀ g,  Γ0 = A q̈0 + b + g.
  const Model& m = puma();
  ControllerConfig cfg;
  cfg.law = ControlLaw::Reduced;
  cfg.friction_compensation = false;  // the identity is the law's; friction is checked on its own
  ASSERT_TRUE(parseFrictionHandling("off", cfg.friction));
  OperationalSpaceController ctl(m, cfg);
  for (const auto& sp : singularPoses()) {
    VectorX q = sp.q;
    q[1] += 0.005;
    const VectorX qd = vec({0.1, -0.2, 0.15, 0.3, -0.1, 0.2});
    const ModelState ms = stateAt(q, qd);
    PumaSingularityModel det(pumaGeometryFromModel(m), RegionDetectorConfig{});
    RegionState rs;
    det.update(ms, rs);
    ASSERT_TRUE(rs.regions[sp.region].active) << sp.name;
    TaskReference ref;
    ref.p = ms.X_WE.p + Vector3d(0.001, -0.002, 0.0015);
    ref.R = Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Vector3d(0, 0, 1))) * Eigen::Quaterniond(ms.X_WE.R);
    ref.v = Vector3d(0.01, 0.02, -0.01);
    ref.w = Vector3d(0.0, 0.05, 0.0);
    ref.a = Vector3d(0.1, 0.0, 0.2);
    VectorX tau(6);
    ControllerStatus st;
    ctl.reset();
    ctl.update(0.0, ms, rs, ref, tau, st);
    ASSERT_FALSE(st.held);

    TaskDirections D(6, 0);
    for (int i = 0; i < rs.count; ++i)
      if (rs.regions[i].active) {
        D.conservativeResize(6, D.cols() + 1);
        D.col(D.cols() - 1) = rs.regions[i].direction;
      }
    ReducedTask rt;
    reducedTask(ms, D, rt);
    Vector6 e, ed, Fstar;
    e << ref.p - ms.X_WE.p, quaternionLog(ref.R * Eigen::Quaterniond(ms.X_WE.R).conjugate());
    ed << ref.v - ms.twist.head<3>(), ref.w - ms.twist.tail<3>();
    Vector6 a_d;
    a_d << ref.a, ref.wd;
    Fstar = a_d + 40.0 * ed + 400.0 * e;
    const Eigen::VectorXd Fr_star = rt.P * Fstar;
    const Eigen::MatrixXd Jr = rt.Jr, Lr = rt.Lambda_r, Jbar = rt.Jbar_r, N = rt.N_r;
    const Eigen::VectorXd mu = Jbar.transpose() * Eigen::VectorXd(ms.b) - Lr * (rt.P * ms.Jdot_qd);
    const Eigen::VectorXd p = Jbar.transpose() * Eigen::VectorXd(ms.g);
    const Eigen::VectorXd F = Lr * Fr_star + mu + p;
    const Eigen::VectorXd qdd0 = -cfg.null_damping * Eigen::VectorXd(qd);
    const Eigen::VectorXd Gamma0 = Eigen::MatrixXd(ms.A) * qdd0 + Eigen::VectorXd(ms.b) + Eigen::VectorXd(ms.g);
    const Eigen::VectorXd Gamma = Jr.transpose() * F + N.transpose() * Gamma0;
    EXPECT_LT((Eigen::VectorXd(tau) - Gamma).cwiseAbs().maxCoeff(), 1e-8 * (1 + Gamma.cwiseAbs().maxCoeff())) << sp.name;
  }
}

TEST(Controller, FullLawEqualsInverseDynamicsOfTheDesiredTaskAcceleration) {
  // Away from singularities Γ = A J⁻¹ (F* − J̇q̇) + b + g.
  const Model& m = puma();
  ControllerConfig cfg;
  cfg.law = ControlLaw::Osc;
  cfg.friction_compensation = false;  // the identity is the law's; friction is checked on its own
  ASSERT_TRUE(parseFrictionHandling("off", cfg.friction));
  OperationalSpaceController ctl(m, cfg);
  const VectorX q = vec({0.2, 0.7, -2.6, 0.5, 0.8, -0.3}), qd = vec({0.1, 0.2, -0.1, 0.3, 0.2, -0.2});
  const ModelState ms = stateAt(q, qd);
  RegionState rs;
  TaskReference ref;
  ref.p = ms.X_WE.p + Vector3d(0.002, 0, -0.001);
  ref.R = Eigen::Quaterniond(ms.X_WE.R);
  VectorX tau(6);
  ControllerStatus st;
  ctl.update(0.0, ms, rs, ref, tau, st);
  Vector6 Fstar;
  Fstar << 400.0 * (ref.p - ms.X_WE.p) - 40.0 * ms.twist.head<3>(), -40.0 * ms.twist.tail<3>();
  const Eigen::MatrixXd J = ms.J;
  const Eigen::VectorXd expected =
      Eigen::MatrixXd(ms.A) * J.inverse() * (Eigen::VectorXd(Fstar) - Eigen::VectorXd(ms.Jdot_qd)) + Eigen::VectorXd(ms.b + ms.g);
  EXPECT_LT((Eigen::VectorXd(tau) - expected).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Controller, NeverOutputsANonFiniteTorque) {
  const Model& m = puma();
  for (const auto& name : controlLawNames()) {
    ControllerConfig cfg;
    ASSERT_TRUE(parseControlLaw(name, cfg.law));
    OperationalSpaceController ctl(m, cfg);
    ModelState ms = stateAt(singularPoses()[0].q, VectorX::Zero(6));  // exactly wrist-singular
    RegionState rs;
    TaskReference ref;
    ref.p = ms.X_WE.p + Vector3d(0, 0.01, 0);
    ref.R = Eigen::Quaterniond(ms.X_WE.R);
    VectorX tau(6);
    ControllerStatus st;
    ctl.update(0.0, ms, rs, ref, tau, st);
    EXPECT_TRUE(tau.allFinite()) << name;
    ms.q[2] = std::nan("");
    ms.J(0, 0) = std::nan("");
    ctl.update(0.001, ms, rs, ref, tau, st);
    EXPECT_TRUE(tau.allFinite()) << name;
  }
}

TEST(Controller, TorqueLimitsClampEachJoint) {
  const Model& m = puma();
  ControllerConfig cfg;
  cfg.law = ControlLaw::Osc;
  cfg.torque_limit_fraction = 0.5;
  OperationalSpaceController ctl(m, cfg);
  const ModelState ms = stateAt(vec({0.2, 0.7, -2.6, 0.5, 0.8, -0.3}), VectorX::Zero(6));
  RegionState rs;
  TaskReference ref;
  ref.p = ms.X_WE.p + Vector3d(0.5, 0, 0);  // a huge error: every joint wants a large torque
  ref.R = Eigen::Quaterniond(ms.X_WE.R);
  VectorX tau(6);
  ControllerStatus st;
  ctl.update(0.0, ms, rs, ref, tau, st);
  EXPECT_GT(st.clamped, 0);
  for (int i = 0; i < 6; ++i) EXPECT_LE(std::abs(tau[i]), 0.5 * m.bodies[i].effort + 1e-12) << i;
}

TEST(Controller, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const auto& n : controlLawNames()) {
    ControlLaw law;
    ASSERT_TRUE(parseControlLaw(n, law));
    EXPECT_EQ(n, controlLawName(law));
  }
  ControlLaw law;
  EXPECT_FALSE(parseControlLaw("pid", law));
  EXPECT_EQ(controlLawNames().size(), 6u);
}

// ---- Re-planner ----
TEST(Generator, ReplansAtATypeOneExitFromTheMeasuredStateKeepingTheEndTime) {
  const Model& m = puma();
  ReplanConfig cfg;
  cfg.enabled = true;
  TrajectoryGenerator gen(cfg);
  Pose start;
  start.p = Vector3d(0.8, -0.15, 0.0);
  Move mv;
  mv.position = Vector3d(0.6, -0.15, 0.0);
  mv.duration = 4.0;
  gen.start(0.0, start, {mv});
  ModelState ms(m.dof());
  ms.X_WE = start;
  RegionState rs;
  rs.count = 1;
  rs.regions[0].type = 1;
  rs.regions[0].active = true;
  rs.regions[0].direction << 1, 0, 0, 0, 0, 0;
  TaskReference ref;
  GeneratorStatus gs;
  gen.update(0.0, ms, rs, ref, gs);
  EXPECT_FALSE(gs.replanned);
  // Exit at t = 0.5 with the arm ahead of the desired trajectory and moving.
  rs.regions[0].active = false;
  ms.X_WE.p = Vector3d(0.79, -0.15, 0.001);
  ms.twist << -0.05, 0.0, 0.002, 0, 0, 0;
  gen.update(0.5, ms, rs, ref, gs);
  EXPECT_TRUE(gs.replanned);
  EXPECT_EQ(gs.replans, 1);
  EXPECT_LT((ref.p - ms.X_WE.p).norm(), 1e-15);  // continuous in position...
  EXPECT_LT((ref.v - ms.twist.head<3>()).norm(), 1e-15);  // ...and velocity
  EXPECT_NEAR(gen.current().endTime(), 4.0, 1e-12);  // the paper's T − time inside, for a start inside
  EXPECT_NEAR(gs.inside_time, 0.5, 1e-12);
  EXPECT_LT((gen.current().at(4.0).p - mv.position).norm(), 1e-12);
}

TEST(Generator, LowerBoundOnTheReplannedDuration) {
  ReplanConfig cfg;
  cfg.enabled = true;
  cfg.min_duration = 0.3;
  cfg.max_speed = 0.5;
  TrajectoryGenerator gen(cfg);
  Pose start;
  Move mv;
  mv.position = Vector3d(0.5, 0, 0);
  mv.duration = 1.0;
  gen.start(0.0, start, {mv});
  ModelState ms(6);
  RegionState rs;
  rs.count = 1;
  rs.regions[0].type = 1;
  rs.regions[0].active = true;
  rs.regions[0].direction << 1, 0, 0, 0, 0, 0;
  TaskReference ref;
  GeneratorStatus gs;
  gen.update(0.0, ms, rs, ref, gs);
  rs.regions[0].active = false;  // exits at 0.95 s, still at the start: 0.5 m left
  gen.update(0.95, ms, rs, ref, gs);
  ASSERT_TRUE(gs.replanned);
  EXPECT_NEAR(gen.current().duration(), 1.875 * 0.5 / 0.5, 1e-12);
}

TEST(Generator, RunsMovesInSequence) {
  TrajectoryGenerator gen;
  Pose start;
  Move a, b;
  a.position = Vector3d(0.1, 0, 0);
  a.duration = 1.0;
  b.position = Vector3d(0.1, 0.2, 0);
  b.duration = 2.0;
  gen.start(0.0, start, {a, b});
  ModelState ms(6);
  RegionState rs;
  TaskReference ref;
  GeneratorStatus gs;
  gen.update(1.0, ms, rs, ref, gs);
  EXPECT_LT((ref.p - a.position).norm(), 1e-12);
  gen.update(2.0, ms, rs, ref, gs);
  EXPECT_LT((ref.p - Vector3d(0.1, 0.1, 0)).norm(), 1e-12);
  gen.update(3.5, ms, rs, ref, gs);
  EXPECT_LT((ref.p - b.position).norm(), 1e-12);
  EXPECT_EQ(gs.move, 2);
}

// ---- Metrics on synthetic signals with known answers ----
MetricsInput synthetic(int n, double dt) {
  MetricsInput in;
  in.scenario = "synthetic";
  in.controller = "none";
  in.effort_limits = VectorX::Constant(2, 10.0);
  in.region_names = {"a", "b"};
  for (int k = 0; k < n; ++k) {
    CycleSample s;
    s.t = k * dt;
    s.q = VectorX::Zero(2);
    s.qd = VectorX::Zero(2);
    s.tau = VectorX::Zero(2);
    in.samples.push_back(s);
  }
  return in;
}

TEST(Metrics, KnownAnswers) {
  const double dt = 1e-3;
  MetricsInput in = synthetic(3001, dt);  // 3 s
  in.goal_position = Vector3d(1, 0, 0);
  for (int k = 0; k <= 3000; ++k) {
    CycleSample& s = in.samples[k];
    const double t = s.t;
    // Position approaches the goal; error to the goal < 1 mm and speed < 1 mm/s from t = 2 s.
    s.p = t < 2.0 ? Vector3d(1 - 0.01 * (2.0 - t), 0, 0) : Vector3d(1, 0, 0);
    s.v = t < 2.0 ? Vector3d(0.01, 0, 0) : Vector3d::Zero();
    s.p_d = s.p + Vector3d(0, 0.002, 0);  // 2 mm tracking error throughout
    s.tau << (k == 1500 ? 7.0 : 1.0), (k >= 2500 ? 12.0 : 0.0);  // one 6 N m spike, saturation at the end
    s.qd << 0.5 * std::sin(t), -1.25;
    s.inside[0] = (k >= 1000 && k < 1200) || (k >= 1500 && k < 1501);  // two visits of region a
    s.inside[1] = false;
  }
  const Metrics m = computeMetrics(in);
  ASSERT_TRUE(m.time_to_goal_s.has_value());
  EXPECT_NEAR(*m.time_to_goal_s, 2.0, 1.5e-3);
  EXPECT_NEAR(m.final_position_error_mm, 0.0, 1e-12);
  EXPECT_NEAR(m.max_position_error_mm, 2.0, 1e-9);
  EXPECT_NEAR(m.rms_position_error_mm, 2.0, 1e-9);
  ASSERT_TRUE(m.rms_error_inside_mm.has_value());
  EXPECT_NEAR(*m.rms_error_inside_mm, 2.0, 1e-9);
  EXPECT_EQ(m.boundary_crossings.at("a"), 4);
  EXPECT_EQ(m.boundary_crossings.at("b"), 0);
  EXPECT_NEAR(m.time_inside_s, 0.201, 1e-9);
  EXPECT_NEAR(m.max_torque_jump, 12.0, 1e-12);  // the saturation step at k = 2500
  ASSERT_TRUE(m.max_torque_jump_at_exit.has_value());
  EXPECT_NEAR(*m.max_torque_jump_at_exit, 6.0, 1e-12);  // the spike is the cycle before the exit at 1501
  EXPECT_NEAR(m.peak_torque_ratio, 1.2, 1e-12);
  EXPECT_EQ(m.saturated_cycles, 501);
  EXPECT_NEAR(m.peak_joint_speed, 1.25, 1e-12);
}

TEST(Metrics, NeverReachingTheGoalGivesNull) {
  MetricsInput in = synthetic(1000, 1e-3);
  in.goal_position = Vector3d(1, 0, 0);
  for (auto& s : in.samples) s.p = Vector3d(0.5, 0, 0);
  const Metrics m = computeMetrics(in);
  EXPECT_FALSE(m.time_to_goal_s.has_value());
  EXPECT_FALSE(m.rms_error_inside_mm.has_value());
  EXPECT_FALSE(m.max_torque_jump_at_exit.has_value());
  EXPECT_NEAR(m.final_position_error_mm, 500.0, 1e-9);
  EXPECT_NE(metricsToJson(m).find("\"time_to_goal_s\": null"), std::string::npos);
}

TEST(Metrics, JerkOfACubicIsItsConstantThirdDerivative) {
  // x = c t³: d³x/dt³ = 6c; the moving averages leave a cubic's third difference unchanged away
  // from the ends, so ∫ (6c)² dt over the interior is known.
  const double dt = 1e-3, c = 0.5;
  MetricsInput in = synthetic(4001, dt);
  for (auto& s : in.samples) s.p = Vector3d(c * s.t * s.t * s.t, 0, 0);
  const Metrics m = computeMetrics(in);
  const int h = kJerkFilterWindow / 2;
  const double duration = (4001 - 2 * h - (4 * h + 3)) * dt;  // the interior the integral covers
  EXPECT_NEAR(m.jerk_integral, 36 * c * c * duration, 1e-6 * 36 * c * c * duration);
}

TEST(Metrics, JsonHasTheIssueKeys) {
  MetricsInput in = synthetic(10, 1e-3);
  const std::string j = metricsToJson(computeMetrics(in));
  for (const char* key : {"scenario", "controller", "nominal_duration_s", "time_to_goal_s", "final_position_error_mm",
                          "max_position_error_mm", "rms_position_error_mm", "max_orientation_error_deg",
                          "rms_error_inside_mm", "max_torque_jump", "max_torque_jump_at_exit", "torque_steps", "boundary_crossings",
                          "time_inside_s", "jerk_integral", "peak_torque_ratio", "saturated_cycles", "peak_joint_speed"})
    EXPECT_NE(j.find(std::string("\"") + key + "\""), std::string::npos) << key;
}

// ---- Torque steps and the noise floor on a hand-built run with known answers ----
// Two joints, one region "a" (inside for cycles 500..1499), 1 kHz. Joint 1 alternates 0, 0.1 N m
// (every step 0.1). Added: joint 2 +0.7 from cycle 200 (outside); +2 from 500 (the entry's cycle);
// inside noise 0.3 (k mod 2) on joint 2 for 600 <= k < 1400 (steps 0.3 at k = 601 .. 1400); a 5 N m
// spike on joint 1 at k = 1000 (steps 4.9 at 1000 and 1001); joint 1 +3 from 1503 (exit + 3: 3.1);
// a re-plan at 1800 and joint 2 +1.5 from 1802 (re-plan + 2). The windows [500, 510), [1500, 1510),
// [1800, 1810) hold 30 of the 2000 steps; the 1970 quiet ones are 1169 x 0.1, 798 x 0.3, 0.7 and
// 2 x 4.9, so the p99 (rank ceil(0.99 * 1970) = 1951) is 0.3. Inside alone (990 quiet steps:
// 190 x 0.1, 798 x 0.3, 2 x 4.9; rank 981) 0.3; outside alone (980: 979 x 0.1, 0.7; rank 971) 0.1.
MetricsInput handBuiltSteps() {
  MetricsInput in = synthetic(2001, 1e-3);
  in.region_names = {"a"};
  for (int k = 0; k <= 2000; ++k) {
    CycleSample& s = in.samples[k];
    s.tau[0] = 0.1 * (k % 2) + (k == 1000 ? 5.0 : 0.0) + (k >= 1503 ? 3.0 : 0.0);
    s.tau[1] = (k >= 200 ? 0.7 : 0.0) + (k >= 500 ? 2.0 : 0.0) + (k >= 600 && k < 1400 ? 0.3 * (k % 2) : 0.0) +
               (k >= 1802 ? 1.5 : 0.0);
    s.inside[0] = k >= 500 && k < 1500;
    s.replanned = k == 1800;
  }
  return in;
}

TEST(TorqueSteps, KnownStepsPlacesAndFloor) {
  const MetricsInput in = handBuiltSteps();
  const Metrics m = computeMetrics(in);
  const TorqueSteps& ts = m.torque_steps;
  using W = TorqueStep::Where;
  EXPECT_NEAR(ts.worst.value, 4.9, 1e-12);
  EXPECT_NEAR(ts.worst.t, 1.0, 1e-12);
  EXPECT_EQ(ts.worst.joint, 1);
  EXPECT_EQ(ts.worst.where, W::Inside);
  EXPECT_EQ(ts.worst.region, "a");
  ASSERT_EQ(ts.per_joint.size(), 2u);
  EXPECT_NEAR(ts.per_joint[0].value, 4.9, 1e-12);
  EXPECT_NEAR(ts.per_joint[1].value, 2.0, 1e-12);
  EXPECT_NEAR(ts.per_joint[1].t, 0.5, 1e-12);
  EXPECT_EQ(ts.per_joint[1].where, W::Entry);
  EXPECT_EQ(ts.per_joint[1].cycles_after, 0);
  const auto& a = ts.regions.at("a");
  ASSERT_TRUE(a.inside && a.entry && a.exit);
  EXPECT_NEAR(a.inside->value, 4.9, 1e-12);
  EXPECT_NEAR(a.entry->value, 2.0, 1e-12);
  EXPECT_EQ(a.entry->joint, 2);
  EXPECT_NEAR(a.exit->value, 3.1, 1e-12);
  EXPECT_EQ(a.exit->cycles_after, 3);
  EXPECT_EQ(a.exit->joint, 1);
  EXPECT_NEAR(a.exit->t, 1.503, 1e-12);
  ASSERT_TRUE(ts.event.has_value());
  EXPECT_EQ(ts.event->where, W::Replan);
  EXPECT_NEAR(ts.event->value, 1.5, 1e-12);
  EXPECT_EQ(ts.event->cycles_after, 2);
  EXPECT_EQ(ts.quiet_steps, 1970);
  ASSERT_TRUE(ts.floor && ts.floor_inside && ts.floor_outside);
  EXPECT_NEAR(*ts.floor, 0.3, 1e-12);
  EXPECT_NEAR(*ts.floor_inside, 0.3, 1e-12);
  EXPECT_NEAR(*ts.floor_outside, 0.1, 1e-12);
  EXPECT_NEAR(*ts.worst_over_floor, 4.9 / 0.3, 1e-9);
  EXPECT_EQ(ts.clean, std::optional<bool>(false));
  // The scalar metrics agree.
  EXPECT_NEAR(m.max_torque_jump, 4.9, 1e-12);
  EXPECT_NEAR(*m.max_torque_jump_at_exit, 3.1, 1e-12);
  EXPECT_NEAR(*m.torque_jump_noise_floor, 0.3, 1e-12);
}

TEST(TorqueSteps, CleanWhenWithinThreeTimesTheFloorAndEventsNameTheirSteps) {
  MetricsInput in = handBuiltSteps();
  for (int k = 0; k <= 2000; ++k) {  // no spike and a 0.85 N m exit step: 0.85 <= 3 x 0.3
    CycleSample& s = in.samples[k];
    s.tau[0] = 0.1 * (k % 2) + (k >= 1503 ? 0.75 : 0.0);
    s.tau[1] = (k >= 600 && k < 1400 ? 0.3 * (k % 2) : 0.0);
    s.switched = k == 300;  // a controller switch with a 0.5 N m step in its window
    if (k >= 305) s.tau[1] += 0.5;
  }
  const TorqueSteps ts = computeTorqueSteps(in);
  EXPECT_NEAR(ts.worst.value, 0.85, 1e-12);
  EXPECT_EQ(ts.worst.where, TorqueStep::Where::Exit);
  EXPECT_EQ(ts.clean, std::optional<bool>(true));
  ASSERT_TRUE(ts.event.has_value());
  EXPECT_EQ(ts.event->where, TorqueStep::Where::Switch);
  EXPECT_EQ(ts.event->cycles_after, 5);
  EXPECT_NEAR(ts.event->value, 0.5, 1e-12);
  // An entry and a re-plan at one cycle: the region's event names the step.
  in.samples[500].replanned = true;
  EXPECT_EQ(computeTorqueSteps(in).regions.at("a").entry->where, TorqueStep::Where::Entry);
  // Saturated cycles (|τ1| = 10.5 > 10 N m for 1700 <= k < 1720) are not quiet: the 21 steps that
  // touch them leave the floor's sample, whose value stays.
  const int quiet_before = computeTorqueSteps(in).quiet_steps;
  const double floor_before = *computeTorqueSteps(in).floor;
  for (int k = 1700; k < 1720; ++k) in.samples[k].tau[0] = 10.5;
  const TorqueSteps sat = computeTorqueSteps(in);
  EXPECT_EQ(sat.quiet_steps, quiet_before - 21);
  EXPECT_EQ(*sat.floor, floor_before);
  EXPECT_EQ(sat.worst.where, TorqueStep::Where::Outside);
  EXPECT_NEAR(sat.worst.value, 10.5 - 0.75, 1e-12);  // leaving it at k = 1720 (τ1 back to 0 + 0.75)
  EXPECT_NEAR(sat.worst.t, 1.72, 1e-12);
  // A run that is never quiet has no floor, and then no verdict.
  MetricsInput one = synthetic(2, 1e-3);
  one.region_names = {"a"};
  one.samples[1].inside[0] = true;
  const TorqueSteps none = computeTorqueSteps(one);
  EXPECT_FALSE(none.floor.has_value());
  EXPECT_FALSE(none.clean.has_value());
  EXPECT_TRUE(none.regions.at("a").entry.has_value());
}

// ---- Scenarios ----
TEST(Scenario, ShippedScenariosLoadAndStartWhereTheySay) {
  const auto names = scenarioNames();
  for (const char* n : {"wrist-crossing", "elbow-retraction", "shoulder-crossing", "wrist-hold", "boundary-graze"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& n : names) {
    const Scenario sc = loadScenario(n);
    EXPECT_EQ(sc.name, n);
    EXPECT_GT(sc.nominalDuration(), 0.0);
  }
  const Scenario wc = loadScenario("wrist-crossing");
  EXPECT_LT((wc.moves.back().position - Vector3d(0.681, 0.150, 0.50)).norm(), 1e-12);
}

void expectScenarioError(const std::string& body, const std::string& needle) {
  const std::string xml = "<scenario name='bad'>\n" + body + "\n</scenario>\n";
  try {
    parseScenario(xml, "bad.xml");
    ADD_FAILURE() << "accepted: " << body;
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Scenario, DevicesAreRefusedBeforeReading) {
  for (const char* path : {"/dev/null", "/dev/zero"}) {
    try {
      loadScenario(path);
      ADD_FAILURE() << path << " was accepted as a scenario";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), std::string(path) + ": not a regular file (a scenario file was expected)");
    }
  }
}

TEST(Scenario, BadFilesAreRefusedWithFileLineAndField) {
  const std::string init = "<initial q='0 0.7 -2.6 0 0.8 0'/>";
  expectScenarioError(init + "\n<move position='0.5 0 0.2'/>", "bad.xml:3: <move>: missing attribute 'duration'");
  expectScenarioError(init + "\n<move duration='2' position='1.5 0 0.2'/>", "bad.xml:3: <move> attribute 'position': the goal (1.5, 0, 0.2) is outside the workspace");
  expectScenarioError(init + "\n<move duration='2' position='0.05 0 0.2'/>", "inside the unreachable cylinder");
  expectScenarioError(init + "\n<move duration='2' position='0.5 0'/>", "bad.xml:3: <move> attribute 'position': expected 3 numbers, got 2");
  expectScenarioError(init + "\n<move duration='abc' position='0.5 0 0.2'/>", "bad.xml:3: <move> attribute 'duration': expected numbers");
  expectScenarioError("<move duration='2' position='0.5 0 0.2'/>", "bad.xml:1: <scenario>: missing element <initial");
  expectScenarioError(init + "\n<mvoe duration='2'/>", "bad.xml:3: unknown element <mvoe>");
  expectScenarioError(init + "\n<plant dt='0.001' fricton='on'/>", "bad.xml:3: <plant>: unknown attribute 'fricton'");
  expectScenarioError(init + "\n<plant encoder_counts='4000'/>", "bad.xml:3: <plant>: unknown attribute 'encoder_counts'");
  expectScenarioError(init + "\n<sensors velocity='tacho'/>",
                      "bad.xml:3: <sensors> attribute 'velocity': expected estimated|difference|exact, got 'tacho'");
  expectScenarioError(init + "\n<sensors bandwidth='5000'/>", "bad.xml:3: <sensors> attribute 'bandwidth': 5000.000000 rad/s is above 1/dt");
  expectScenarioError(init + "\n<sensors noise='-1'/>", "bad.xml:3: <sensors> attribute 'noise'");
  expectScenarioError(init + "\n<sensors seed='1.5'/>", "bad.xml:3: <sensors> attribute 'seed': expected a whole number");
  expectScenarioError("<initial q='0 0.7 -2.6 0 0.8'/>", "bad.xml:2: <initial> attribute 'q': expected 6 numbers, got 5");
  expectScenarioError("<initial q='0 0.7 3.0 0 0.8 0'/>", "joint3 = 3.000000 rad is outside its limits");
  expectScenarioError(init + "\n<start position='0.9 0 0'/>", "bad.xml:3: <start> attribute 'position': the initial configuration puts");
  try {
    loadScenario("no-such-scenario");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("valid: boundary-graze, elbow-exit-behind, elbow-retraction"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace singularis
