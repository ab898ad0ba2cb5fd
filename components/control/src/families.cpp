#include "singularis/control/families.hpp"

#include "singularis/control/regions.hpp"
#include "singularis/model/dynamics.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace singularis {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A splitmix64 stream: uniform doubles in [0, 1) from the top 53 bits.
struct Stream {
  std::uint64_t state;
  std::uint64_t next() {
    state += 0x9E3779B97F4A7C15ull;
    return splitmix64(state);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

// The UR5e's analytic factors of det J = s3 s5 a2 a3 (c2 a2 + c23 a3 + s234 d5) (docs/method.md;
// tests/model/test_ur5e.cpp derives and checks them), with a2, a3, d5 read from the model's joint
// origins (joint3 at a2 along x, joint4 at a3, joint6 at d5 along z).
double ur5eShoulder(const Model& m, const VectorX& q) {
  const double a2 = m.bodies[2].X_PJ.p.x(), a3 = m.bodies[3].X_PJ.p.x(), d5 = m.bodies[5].X_PJ.p.z();
  return std::cos(q[1]) * a2 + std::cos(q[1] + q[2]) * a3 + std::sin(q[1] + q[2] + q[3]) * d5;
}

std::vector<FamilySpec> makeFamilies() {
  const std::array<double, 6> spread = {0.05, 0.05, 0.05, 0.05, 0.05, 0.05};
  auto puma = [](const char* which) {
    return [which](const Model& m, const VectorX& q) {
      const PumaFactors f = pumaSingularityFactors(pumaGeometryFromModel(m), q);
      const std::string w = which;
      return w == "wrist" ? f.wrist : w == "elbow" ? f.elbow : f.shoulder;
    };
  };
  std::vector<FamilySpec> v;
  FamilySpec f;
  f.name = "puma-wrist", f.id = 1, f.base = "wrist-crossing", f.region = "wrist", f.singularity = "wrist";
  f.start_spread = spread, f.named = puma("wrist");
  v.push_back(f);
  // The elbow retraction starts inside (s = −0.01 m of s0 = 0.04 m); q3 moves s by 0.43 m/rad there,
  // so its spread is kept to ±0.015 rad (s in −0.016 .. −0.004 m: inside, on the same branch).
  f.name = "puma-elbow", f.id = 2, f.base = "elbow-retraction", f.region = "elbow", f.singularity = "elbow";
  f.starts_inside = true, f.start_spread = {0.05, 0.05, 0.015, 0.05, 0.05, 0.05}, f.named = puma("elbow");
  v.push_back(f);
  f.name = "puma-shoulder", f.id = 3, f.base = "shoulder-crossing", f.region = "shoulder", f.singularity = "shoulder";
  f.starts_inside = false, f.start_spread = spread, f.named = puma("shoulder");
  v.push_back(f);
  f.name = "ur5e-wrist", f.id = 4, f.base = "ur5e-wrist-crossing", f.region = "svd", f.singularity = "wrist";
  f.named = [](const Model&, const VectorX& q) { return std::sin(q[4]); };
  v.push_back(f);
  // The UR5e elbow retraction starts at q3 = 0.05 rad inside σmin/σmax <= 0.02; q3 spread ±0.01 rad.
  f.name = "ur5e-elbow", f.id = 5, f.base = "ur5e-elbow-retraction", f.region = "svd", f.singularity = "elbow";
  f.starts_inside = true, f.start_spread = {0.05, 0.05, 0.01, 0.05, 0.05, 0.05};
  f.named = [](const Model&, const VectorX& q) { return std::sin(q[2]); };
  v.push_back(f);
  f.name = "ur5e-shoulder", f.id = 6, f.base = "ur5e-shoulder-crossing", f.region = "svd", f.singularity = "shoulder";
  f.starts_inside = false, f.start_spread = spread, f.named = ur5eShoulder;
  v.push_back(f);
  return v;
}

std::string num(double x) {
  std::ostringstream o;
  o << std::setprecision(17) << x;
  return o.str();
}

std::string vec(const VectorX& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? " " : "") + num(v[i]);
  return s;
}

std::string vec3(const Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// The other region (not the family's) that the path comes closest to, or null.
const PathMeasure::Region* closestOther(const PathMeasure& m, const std::string& region) {
  const PathMeasure::Region* best = nullptr;
  for (const auto& r : m.regions)
    if (r.name != region && (!best || r.min_ratio < best->min_ratio)) best = &r;
  return best;
}

}  // namespace

const char* pathSetName(PathSet s) { return s == PathSet::Train ? "train" : "test"; }

bool parsePathSet(const std::string& name, PathSet& s) {
  if (name == "train") s = PathSet::Train;
  else if (name == "test") s = PathSet::Test;
  else return false;
  return true;
}

const std::vector<FamilySpec>& scenarioFamilies() {
  static const std::vector<FamilySpec> families = makeFamilies();
  return families;
}

const FamilySpec& familyByName(const std::string& name) {
  std::string list;
  for (const FamilySpec& f : scenarioFamilies()) {
    if (f.name == name) return f;
    list += (list.empty() ? "" : ", ") + f.name;
  }
  throw ScenarioError("unknown scenario family '" + name + "' (valid: " + list + ")");
}

std::uint64_t splitmix64(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t pathSeed(PathSet set, const FamilySpec& f, std::uint64_t index) {
  const std::uint64_t tag = set == PathSet::Train ? 1 : 2;
  return splitmix64((tag << 56) | (static_cast<std::uint64_t>(f.id & 0xFF) << 48) | (index & ((1ull << 48) - 1)));
}

std::string scenarioToXml(const Scenario& sc, const std::string& description) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<scenario name=\"" << escape(sc.name) << "\">\n";
  o << "  <description>" << escape(description) << "</description>\n";
  o << "  <robot urdf=\"" << escape(sc.urdf) << "\"/>\n";
  o << "  <plant dt=\"" << num(sc.dt) << "\" friction=\"" << (sc.friction ? "on" : "off") << "\" limits=\""
    << (sc.limits ? "on" : "off") << "\"/>\n";
  const SensorConfig& s = sc.sensors;
  o << "  <sensors encoder_counts=\"" << num(s.encoder_counts) << "\" velocity=\"" << velocityName(s.velocity)
    << "\" bandwidth=\"" << num(s.velocity_bandwidth) << "\" damping=\"" << num(s.velocity_damping) << "\" noise=\""
    << num(s.noise_counts) << "\" seed=\"" << s.seed << "\"/>\n";
  if (sc.payload_mass > 0.0)
    o << "  <payload mass=\"" << num(sc.payload_mass) << "\" com=\"" << vec3(sc.payload_com) << "\"/>\n";
  o << "  <initial q=\"" << vec(sc.q0) << "\" qd=\"" << vec(sc.qd0) << "\"/>\n";
  o << "  <controlled_point frame=\"" << escape(sc.frame) << "\" offset=\"" << vec3(sc.offset) << "\"/>\n";
  const RegionDetectorConfig& r = sc.regions;
  o << "  <regions model=\"" << singularityModelName(r.model) << "\" wrist=\"" << num(r.wrist) << "\" elbow=\""
    << num(r.elbow) << "\" shoulder=\"" << num(r.shoulder) << "\" hysteresis=\"" << num(r.hysteresis) << "\" svd=\""
    << num(r.svd_threshold) << "\"" << (r.shoulder_type == 2 ? " shoulder_type=\"2\"" : "") << "/>\n";
  Eigen::Quaterniond R_prev;
  {
    const Model model = buildModelFromUrdfFile(sc.urdf);
    Data data(model);
    R_prev = Eigen::Quaterniond(framePose(model, data, sc.q0, model.frameIndex(sc.frame)).R);
  }
  for (const Move& m : sc.moves) {
    o << "  <move duration=\"" << num(m.duration) << "\" position=\"" << vec3(m.position) << "\"";
    if (m.orientation.coeffs() == R_prev.coeffs()) {
      o << " orientation=\"hold\"/>\n";
    } else {
      const Vector3d ypr = m.orientation.normalized().toRotationMatrix().eulerAngles(2, 1, 0);
      o << " rpy=\"" << num(ypr[2]) << " " << num(ypr[1]) << " " << num(ypr[0]) << "\"/>\n";
    }
    R_prev = m.orientation;
  }
  o << "  <settle duration=\"" << num(sc.settle) << "\"/>\n</scenario>\n";
  return o.str();
}

std::string pathScenarioXml(const FamilySpec& f, const Scenario& base, const PathDraw& d, const std::string& name) {
  const Model model = buildModelFromUrdfFile(base.urdf);
  Data data(model);
  const int frame = model.frameIndex(base.frame);
  Scenario sc = base;
  sc.name = name;
  sc.q0 = base.q0 + d.dq0;
  const Pose X0 = framePose(model, data, base.q0, frame), X1 = framePose(model, data, sc.q0, frame);
  const Vector3d p0 = X0 * base.offset, p1 = X1 * base.offset;
  const Eigen::Quaterniond R0(X0.R), R1(X1.R);
  Eigen::Quaterniond R_prev_base = R0, R_prev = R1;
  const double scale = d.duration / base.nominalDuration();
  for (Move& m : sc.moves) {
    const Move b = m;
    m.position = p1 + (b.position - p0) + d.goal_offset;
    // The same rotation in the tool frame; a held orientation stays held (bit for bit).
    m.orientation = b.orientation.coeffs() == R_prev_base.coeffs() ? R_prev : R1 * (R0.conjugate() * b.orientation);
    m.duration = b.duration * scale;
    R_prev_base = b.orientation;
    R_prev = m.orientation;
  }
  sc.payload_mass = d.payload_mass;
  sc.payload_com = f.payload_com;
  sc.sensors.noise_counts = d.noise_counts;
  sc.sensors.seed = d.noise_seed;
  std::ostringstream desc;
  desc << std::setprecision(4) << "Path " << name << " (seed " << d.seed << ") of the scenario family " << f.name
       << ", drawn around " << f.base << ": start q0 + dq, dq = (" << d.dq0.transpose() << ") rad; goal offset ("
       << d.goal_offset.transpose() * 1e3 << ") mm; " << d.duration << " s; payload " << d.payload_mass << " kg; noise "
       << d.noise_counts << " counts.";
  return scenarioToXml(sc, desc.str());
}

PathCheck checkDraw(const FamilySpec& f, const Scenario& sc) {
  PathCheck c;
  c.measure = measurePath(sc, f.region, {}, f.named);
  const PathMeasure& m = c.measure;
  const PathMeasure::Region* region = nullptr;
  for (const auto& r : m.regions)
    if (r.name == f.region) region = &r;
  if (!region) {
    c.reason = "scenario";
    c.problem = "the scenario's detector has no region '" + f.region + "'";
    return c;
  }
  c.min_ratio = region->min_ratio;
  c.t_min = region->t_min;
  c.inside = region->min_ratio <= 1.0;
  c.start_inside = region->start_inside;
  std::ostringstream why;
  if (m.goal_position_residual > 1e-6 || m.goal_orientation_residual > 1e-5) {
    c.reason = "goal out of reach";
    why << " (IK residual " << m.goal_position_residual << " m, " << m.goal_orientation_residual << " rad)";
  } else if (m.max_position_residual > kMaxPathResidual) {
    c.reason = "path out of reach";
    why << " (IK residual outside the regions up to " << m.max_position_residual << " m)";
  } else if (m.min_limit_margin < kMinLimitMargin) {
    c.reason = "joint limit";
    why << " (joint " << m.limit_joint << " within " << m.min_limit_margin << " rad)";
  } else if (c.min_ratio > kNearRatio) {
    c.reason = "far from the region";
    why << " (min |s|/s0 " << c.min_ratio << ")";
  } else if (const PathMeasure::Region* other = closestOther(m, f.region); other && other->min_ratio < kOtherRegionRatio) {
    c.reason = "near another region";
    why << " (" << other->name << ": min |s|/s0 " << other->min_ratio << ")";
  } else if (c.start_inside != f.starts_inside) {
    c.reason = f.starts_inside ? "starts outside the region" : "starts inside the region";
  }
  c.problem = c.reason + why.str();
  c.valid = c.problem.empty();
  return c;
}

FamilyPath generatePath(const FamilySpec& f, PathSet set, std::uint64_t index) {
  const Scenario base = loadScenario(f.base);
  FamilyPath p;
  p.family = f.name;
  p.set = set;
  p.index = index;
  const std::string name = f.name + "/" + pathSetName(set) + "/" + std::to_string(index);
  const std::uint64_t seed = pathSeed(set, f, index);
  Stream rng{seed};
  const int n = static_cast<int>(base.q0.size());
  for (p.attempts = 1; p.attempts <= kMaxAttempts; ++p.attempts) {
    PathDraw d;
    d.seed = seed;
    d.dq0 = VectorX::Zero(n);
    for (int j = 0; j < n; ++j) d.dq0[j] = rng.uniform(-f.start_spread[j % 6], f.start_spread[j % 6]);
    const double z = rng.uniform(-1.0, 1.0), phi = rng.uniform(0.0, 2.0 * kPi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double len = rng.uniform(0.0, f.offset_max);
    d.goal_offset = len * Vector3d(r * std::cos(phi), r * std::sin(phi), z);
    d.duration = rng.uniform(f.duration_min, f.duration_max);
    d.payload_mass = rng.uniform(0.0, f.payload_max);
    d.noise_counts = rng.uniform(0.0, f.noise_max);
    d.noise_seed = rng.next() >> 11;
    std::string reason, problem;
    try {
      const std::string xml = pathScenarioXml(f, base, d, name);
      Scenario sc = parseScenario(xml, name + ".xml");
      PathCheck c = checkDraw(f, sc);
      if (c.valid) {
        p.draw = d;
        p.check = std::move(c);
        p.xml = xml;
        p.scenario = std::move(sc);
        return p;
      }
      reason = c.reason;
      problem = c.problem;
    } catch (const ScenarioError& e) {  // the parser's checks: the goal outside the workspace, a limit
      problem = e.what();
      reason = problem.find("outside the workspace") != std::string::npos ? "goal outside the workspace" : "scenario";
    }
    p.rejected.push_back(reason);
    p.rejected_problems.push_back(problem);
  }
  throw ScenarioError("scenario family " + f.name + ": path " + name + ": no valid draw in " +
                      std::to_string(kMaxAttempts) + " attempts (last: " + p.rejected_problems.back() + ")");
}

}  // namespace singularis
