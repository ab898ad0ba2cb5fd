// Physical sanity of URDFs: every file of bad_urdf/ is refused with exactly the message of its
// "expect:" comment; the shipped robots are accepted; the triangle inequality is checked against
// inertias computed independently (textbook formulas of solid bodies, point-mass clouds).
#include "singularis/model/model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

namespace singularis {
namespace {
namespace fs = std::filesystem;

const fs::path kDir = fs::path(SINGULARIS_TEST_DIR);

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> corpus() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kDir / "bad_urdf")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class BadUrdf : public testing::TestWithParam<std::string> {};

TEST_P(BadUrdf, RefusedWithItsMessage) {
  const fs::path path = kDir / "bad_urdf" / GetParam();
  std::smatch m;
  const std::string text = readFile(path);
  ASSERT_TRUE(std::regex_search(text, m, std::regex("<!-- expect: (.*) -->"))) << path;
  const std::string expected = (kDir / "bad_urdf").string() + "/" + m[1].str();
  try {
    buildModelFromUrdfFile(path.string());
    FAIL() << GetParam() << " was accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadUrdf, testing::ValuesIn(corpus()), [](const auto& info) {
  std::string n = info.param.substr(0, info.param.find('.'));
  return n;
});

TEST(UrdfSanity, TheCorpusArmWithoutItsDefectAndTheShippedRobotsAreAccepted) {
  EXPECT_NO_THROW(buildModelFromUrdfFile((kDir / "good_two_link.urdf").string()));
  EXPECT_NO_THROW(buildModelFromUrdfFile(defaultUrdfPath()));
  EXPECT_NO_THROW(buildModelFromUrdfFile(dataDirectory() + "/deploy/robots/ur5e.urdf"));
}

TEST(UrdfSanity, ThePumaLinkThreeWaiverIsWhatLetsItsPublishedInertiaThrough) {
  std::string xml = readFile(defaultUrdfPath());
  const std::regex waiver("<singularis:triangle_inequality_waived[^>]*/>");
  ASSERT_TRUE(std::regex_search(xml, waiver));
  xml = std::regex_replace(xml, waiver, "");
  try {
    buildModelFromUrdfString(xml, "puma");
    FAIL() << "link 3's moments (0.066, 0.086, 0.0125) were accepted without the waiver";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("link 'link3'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.086 > 0.0125 + 0.066"), std::string::npos) << e.what();
  }
}

// A one-link arm whose link has `mass` and the inertia I (about its centre of mass).
std::string oneLink(double mass, const Eigen::Matrix3d& I) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<robot name='r'><link name='base'/><link name='body'><inertial><mass value='%.17g'/>"
                "<inertia ixx='%.17g' ixy='%.17g' ixz='%.17g' iyy='%.17g' iyz='%.17g' izz='%.17g'/></inertial></link>"
                "<joint name='j' type='continuous'><parent link='base'/><child link='body'/><axis xyz='0 0 1'/></joint>"
                "</robot>",
                mass, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  return buf;
}

// Refused, or not; the message of a refusal.
std::string refusal(double mass, const Eigen::Matrix3d& I) {
  try {
    buildModelFromUrdfString(oneLink(mass, I));
    return "";
  } catch (const ModelError& e) {
    return e.what();
  }
}

Eigen::Matrix3d rotated(const Eigen::Matrix3d& I, std::mt19937& rng) {
  std::normal_distribution<double> g;
  const Eigen::Matrix3d R = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  return R * I * R.transpose();
}

// Solid cuboid a x b x c of mass m about its centre (textbook): m/12 (b^2 + c^2), ...
Eigen::Matrix3d box(double m, double a, double b, double c) {
  return Eigen::Vector3d(m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b)).asDiagonal();
}

TEST(UrdfSanity, SolidBoxesInAnyOrientationAreAccepted) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> side(0.01, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d I = rotated(box(2.0, side(rng), side(rng), side(rng)), rng);
    EXPECT_EQ(refusal(2.0, I), "") << I;
  }
}

TEST(UrdfSanity, PointMassCloudsAreAccepted) {
  // Sum of m_i (|r_i|^2 1 - r_i r_i^T) about the centre of mass: a rigid body by construction.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), w(0.1, 2.0);
  for (int k = 0; k < 200; ++k) {
    const int n = 3 + k % 5;
    std::vector<Eigen::Vector3d> r(n);
    std::vector<double> m(n);
    double M = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      // Flattened clouds (z scaled down) come close to the plate's edge.
      r[i] = Eigen::Vector3d(u(rng), u(rng), u(rng) * (k % 2 ? 1.0 : 1e-3));
      m[i] = w(rng);
      M += m[i];
      c += m[i] * r[i];
    }
    c /= M;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d d = r[i] - c;
      I += m[i] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    EXPECT_EQ(refusal(M, rotated(I, rng)), "") << I;
  }
}

TEST(UrdfSanity, ThinPlateIsOnTheEdgeAndAnythingBeyondIsRefused) {
  // A thin plate a x b (c = 0): Izz = Ixx + Iyy exactly (perpendicular axis theorem).
  std::mt19937 rng(7);
  const Eigen::Matrix3d plate = box(1.5, 0.4, 0.3, 0.0);
  ASSERT_DOUBLE_EQ(plate(2, 2), plate(0, 0) + plate(1, 1));
  EXPECT_EQ(refusal(1.5, rotated(plate, rng)), "");
  Eigen::Matrix3d beyond = plate;
  beyond(2, 2) *= 1.0 + 1e-4;
  const std::string why = refusal(1.5, rotated(beyond, rng));
  EXPECT_NE(why.find("link 'body'"), std::string::npos) << why;
  EXPECT_NE(why.find("violates the triangle inequality"), std::string::npos) << why;
}

TEST(UrdfSanity, ThinRodIsOnTheEdgeButNotPositiveDefinite) {
  // A thin rod along x: Ixx = 0, Iyy = Izz = m L^2 / 12: Ixx + Iyy = Izz, but no rotational
  // inertia about its axis, which a rigid body of finite size has: refused as not positive definite.
  const Eigen::Matrix3d rod = box(1.0, 0.5, 0.0, 0.0);
  const std::string why = refusal(1.0, rod);
  EXPECT_NE(why.find("is not positive definite"), std::string::npos) << why;
}

TEST(UrdfSanity, ALinkWithoutInertialIsAMasslessFrame) {
  const Model m = buildModelFromUrdfFile((kDir / "good_two_link.urdf").string());
  EXPECT_EQ(m.frames.back().name, "lower");
  EXPECT_DOUBLE_EQ(m.bodies[0].mass, 1.0);  // "lower" adds nothing
}

}  // namespace
}  // namespace singularis
