// Seeded scenario families: for each singularity, paths nobody chose, drawn around a shipped
// scenario (docs/method.md, "The held-out benchmark").
//
// A family names a shipped base scenario and the region it is about. Path i of a family's `train`
// or `test` set is drawn from one 64-bit seed:
//
//   seed = splitmix64(set_tag · 2^56 + family_id · 2^48 + i),   set_tag: train 1, test 2
//
// splitmix64's finaliser is a bijection of 64-bit integers and the packed key is injective
// (i < 2^48), so no train seed equals a test seed, nor a seed of another family. From the seed, in
// this order (a splitmix64 stream, uniform doubles from its top 53 bits; no standard-library
// distribution, so the paths are the same on every platform):
//   1. the start: q0 = base q0 + dq, dq_j uniform in ±start_spread_j (rad);
//   2. the goal offset δ: a direction uniform on the sphere, a length uniform in [0, offset_max];
//   3. the duration, uniform in [duration_min, duration_max];
//   4. the payload mass, uniform in [0, payload_max] at payload_com in the controlled frame;
//   5. the encoder noise, uniform in [0, noise_max] counts, and its seed (53 bits).
// The path is the base's move carried along: it starts at FK(q0), its goal is the base's goal
// displacement (p_goal − p_start) from there plus δ, and its goal orientation is the base's
// relative rotation in the tool frame (R0' R0⁻¹ R_goal). The draw is written as a scenario file
// (pathScenarioXml) and parsed back, so a path runs the same from the file as in the benchmark.
//
// Every draw is checked (checkDraw, by measurePath: IK along the desired path from q0) and redrawn
// from the same stream when it is not valid; the attempts and the reasons are kept.
#pragma once

#include "singularis/control/path_check.hpp"
#include "singularis/control/scenario.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace singularis {

enum class PathSet { Train, Test };
const char* pathSetName(PathSet s);
bool parsePathSet(const std::string& name, PathSet& s);  // "train" | "test"

struct FamilySpec {
  std::string name;           // e.g. "puma-wrist"
  int id = 0;                 // in the seed (never reused)
  std::string base;           // the shipped scenario it is drawn around
  std::string region;         // the detector's region the family is about ("wrist", "elbow", "shoulder", "svd")
  std::string singularity;    // which factor of det J: "wrist", "elbow" or "shoulder"
  bool starts_inside = false; // the path starts inside the region (the elbow retractions)
  std::array<double, 6> start_spread{};  // rad
  double offset_max = 0.025;             // m
  double duration_min = 2.0, duration_max = 10.0;  // s
  double payload_max = 1.0;              // kg
  Vector3d payload_com = Vector3d(0.0, 0.0, 0.1);  // m, in the controlled frame
  double noise_max = 1.0;                // encoder counts
  // The named singular factor of q (the analytic factor of det J that the family crosses); for
  // the PUMA the region detector's factor, for the UR5e s5, s3 or c2 a2 + c23 a3 + s234 d5.
  std::function<double(const Model&, const VectorX&)> named;
};

// The six families: puma-wrist, puma-elbow, puma-shoulder, ur5e-wrist, ur5e-elbow, ur5e-shoulder.
const std::vector<FamilySpec>& scenarioFamilies();
// Throws ScenarioError naming the valid families.
const FamilySpec& familyByName(const std::string& name);

std::uint64_t splitmix64(std::uint64_t x);
std::uint64_t pathSeed(PathSet set, const FamilySpec& f, std::uint64_t index);

// What was drawn for one path.
struct PathDraw {
  std::uint64_t seed = 0;
  VectorX dq0;                       // start perturbation, rad
  Vector3d goal_offset = Vector3d::Zero();  // δ, m, W
  double duration = 0.0;             // s
  double payload_mass = 0.0;         // kg
  double noise_counts = 0.0;
  std::uint64_t noise_seed = 0;
};

// The measured validity of a path. Valid: the scenario file parses (start within the joint limits,
// goals within the workspace), the IK reaches the goal (residual <= 1e-6 m, 1e-5 rad) and follows
// the path outside the regions within kMaxPathResidual, the path keeps kMinLimitMargin from every joint limit, it
// comes within kNearRatio × s0 of the family's region (inside: within s0) and stays clear of every
// other region (|s| above kOtherRegionRatio × its s0: a goal on another region's boundary would
// test that region instead), and it starts inside the region exactly when the family does.
struct PathCheck {
  bool valid = false;
  std::string reason;   // why not, in one of a few words ("goal out of reach", "path out of reach",
                        // "joint limit", "far from the region", "near another region",
                        // "starts outside the region",
                        // "starts inside the region", "scenario"); empty when valid
  std::string problem;  // the same with the figures
  PathMeasure measure;
  double min_ratio = 0.0;  // the family region's min |s| / s0 along the path
  double t_min = 0.0;      // when, s
  bool inside = false;     // min_ratio <= 1
  bool start_inside = false;
};
inline constexpr double kMaxPathResidual = 1e-4;  // m
inline constexpr double kMinLimitMargin = 0.02;    // rad
inline constexpr double kNearRatio = 2.0;
inline constexpr double kOtherRegionRatio = 1.25;

struct FamilyPath {
  std::string family;
  PathSet set = PathSet::Test;
  std::uint64_t index = 0;
  PathDraw draw;
  PathCheck check;
  int attempts = 1;                   // draws until this valid one
  std::vector<std::string> rejected;  // the reasons of the draws before it (PathCheck::reason)
  std::vector<std::string> rejected_problems;  // and their problems
  std::string xml;                    // the scenario file
  Scenario scenario;                  // parsed from xml
};

// Draw path `index` of a family's set (redrawn until valid; throws ScenarioError after
// kMaxAttempts invalid draws: the family's ranges do not fit its base).
inline constexpr int kMaxAttempts = 50;
FamilyPath generatePath(const FamilySpec& f, PathSet set, std::uint64_t index);

// The scenario file of a draw from the base scenario (name: "<family>/<set>/<index>").
std::string pathScenarioXml(const FamilySpec& f, const Scenario& base, const PathDraw& d, const std::string& name);
// Checks a parsed path against its family.
PathCheck checkDraw(const FamilySpec& f, const Scenario& sc);

// A scenario as a scenario file that parses back to the same scenario (numbers to 17 digits).
std::string scenarioToXml(const Scenario& sc, const std::string& description);

}  // namespace singularis
