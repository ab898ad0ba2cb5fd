// The paper's type of each PUMA singularity, measured (singularity_type.hpp; issue 21, item 4),
// checked against independent computations: the null motion against finite differences of the
// forward kinematics (it moves the flange only along the removed direction), and the measure
// against finite differences of the detector's factor s (its gradient along the null motion and
// in full), at the singular poses and at sampled configurations inside each region.
#include "singularis/control/regions.hpp"
#include "singularis/control/singularity_type.hpp"
#include "singularis/model/singularity.hpp"

#include "puma_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace singularis {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Model& arm() { return test::puma(); }

ModelState at(const VectorX& q) { return test::pumaStateAt(q, VectorX::Zero(arm().dof())); }

// The same singular poses as tests/control/test_control.cpp (det J's factors zero there).
struct Pose_ {
  const char* name;
  int region;
  VectorX q;
};
std::vector<Pose_> singular() {
  const PumaGeometry g = pumaGeometryFromModel(arm());
  VectorX wrist(6), elbow(6), shoulder(6);
  wrist << 0.43, 0.95, -2.4, 0.3, 0.0, 0.2;
  elbow << 0.1, 0.3, -kPi / 2 + std::atan2(g.a3, g.d4), 0.4, -0.9, 0.1;
  shoulder << 0.0, 0.0, -3.1, 0.2, -0.5, 0.0;
  const double a = g.a2 + g.a3 * std::cos(shoulder[2]) - g.d4 * std::sin(shoulder[2]);
  const double c = -(g.a3 * std::sin(shoulder[2]) + g.d4 * std::cos(shoulder[2]));
  shoulder[1] = std::atan2(-a, c);
  return {{"wrist", 0, wrist}, {"elbow", 1, elbow}, {"shoulder", 2, shoulder}};
}

Region regionAt(const VectorX& q, int k, SingularityModelKind kind = SingularityModelKind::Puma) {
  RegionDetectorConfig cfg;
  cfg.model = kind;
  const auto model = makeSingularityModel(arm(), cfg);
  RegionState rs;
  model->update(at(q), rs);
  return rs.regions[kind == SingularityModelKind::Puma ? k : 0];
}

// The flange's twist per unit joint motion n, by central differences of the forward kinematics.
Vector6 twistFd(const VectorX& q, const VectorX& n, double h = 1e-5) {
  const ModelState p = at(q + h * n), m = at(q - h * n);
  Vector6 t;
  t.head<3>() = (p.X_WE.p - m.X_WE.p) / (2 * h);
  const Matrix3d dR = p.X_WE.R * m.X_WE.R.transpose();
  t.tail<3>() = 0.5 * Vector3d(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1)) / (2 * h);
  return t;
}

// ∇s by central differences of the detector's factor.
VectorX gradFd(const VectorX& q, int k, SingularityModelKind kind, double h = 1e-6) {
  VectorX g(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    VectorX a = q, b = q;
    a[i] += h;
    b[i] -= h;
    g[i] = (regionAt(a, k, kind).factor - regionAt(b, k, kind).factor) / (2 * h);
  }
  return g;
}

// Configurations inside region k: the singular pose moved by up to ±0.03 rad on every joint
// (seeded), kept when the detector says the region is active.
std::vector<VectorX> inside(const Pose_& sp, int count) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> d(-0.03, 0.03);
  std::vector<VectorX> out{sp.q};
  while (static_cast<int>(out.size()) < count) {
    VectorX q = sp.q;
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] += d(rng);
    if (regionAt(q, sp.region).active) out.push_back(q);
  }
  return out;
}

TEST(SingularityType, TheMeasureAgreesWithFiniteDifferences) {
  for (const auto& sp : singular()) {
    for (const VectorX& q : inside(sp, 12)) {
      const Region r = regionAt(q, sp.region);
      ASSERT_TRUE(r.active) << sp.name;
      const SingularityTypeMeasure m = measureSingularityType(at(q), r);
      EXPECT_EQ(m.null_dim, 1) << sp.name;
      ASSERT_NEAR(m.null_motion.norm(), 1.0, 1e-12) << sp.name;
      // The null motion moves the flange along the removed direction only.
      const Vector6 t = twistFd(q, m.null_motion);
      const Vector6 across = t - r.direction * r.direction.dot(t);
      EXPECT_LT(across.norm(), 1e-6) << sp.name << ": twist " << t.transpose();
      // Its effect on s, against the factor's own finite differences along it...
      const double h = 1e-6;
      const double ds_fd =
          (regionAt(q + h * m.null_motion, sp.region).factor - regionAt(q - h * m.null_motion, sp.region).factor) / (2 * h);
      EXPECT_NEAR(m.ds_along, ds_fd, 1e-7) << sp.name;
      // ...and the cosine against the finite-difference gradient in full.
      const VectorX g = gradFd(q, sp.region, SingularityModelKind::Puma);
      EXPECT_NEAR(m.cosine, std::abs(g.dot(m.null_motion)) / g.norm(), 1e-6) << sp.name;
    }
  }
}

// The paper's definition, measured: at the singular pose and over configurations inside the
// region (p50 / max of the cosine printed; docs/method.md quotes them). The wrist is type 2 (the
// null motion, joints 4 and 6 turning against each other, leaves S5 unchanged: 0 at the pose,
// 0.004 at the median inside), the elbow type 1 (0.80). The shoulder, which the analytic model
// and the paper call type 1, measures 0.081: above the generic model's threshold (0.03), so
// type 1, but its null motion changes s at a tenth of the elbow's rate. The generic model's
// σmin/σmax gives the same figures (0.006, 0.80, 0.081).
TEST(SingularityType, ThePumasSingularitiesMeasured) {
  for (const auto& sp : singular()) {
    std::vector<double> c;
    for (const VectorX& q : inside(sp, 40)) c.push_back(measureSingularityType(at(q), regionAt(q, sp.region)).cosine);
    const double at_pose = c.front();
    std::sort(c.begin(), c.end());
    const double p50 = c[c.size() / 2], mx = c.back();
    VectorX qs = sp.q;
    qs[sp.region == 0 ? 4 : 2] += 0.01;  // the generic model: inside its region, off the kink of σmin
    const double svd = measureSingularityType(at(qs), regionAt(qs, 0, SingularityModelKind::Svd)).cosine;
    std::printf("%s: cosine at the singular pose %.3g; inside the region p50 %.3g, max %.3g (40 configurations); "
                "generic model (σmin/σmax) %.3g\n",
                sp.name, at_pose, p50, mx, svd);
    if (sp.region == 0) {  // type 2
      EXPECT_LT(at_pose, 1e-6) << sp.name;
      EXPECT_LT(mx, 0.03) << sp.name;
      EXPECT_LT(svd, 0.03) << sp.name;
    } else if (sp.region == 1) {  // type 1: measured 0.80 everywhere inside
      EXPECT_GE(c.front(), 0.27) << sp.name;
      EXPECT_GE(svd, 0.27) << sp.name;
    } else {  // type 1 by the threshold, weakly: measured 0.081
      EXPECT_GE(c.front(), 0.03) << sp.name;
      EXPECT_LE(mx, 0.24) << sp.name;
      EXPECT_GE(svd, 0.03) << sp.name;
      EXPECT_LE(svd, 0.24) << sp.name;
    }
  }
}

}  // namespace
}  // namespace singularis
