#include "singularis/control/scenario.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <dirent.h>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace singularis {
namespace {

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& what) const {
    throw ScenarioError(file + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": " + what);
  }
};

std::vector<double> numbers(const Ctx& c, const tinyxml2::XMLElement* e, const char* attr, int count, bool required) {
  const char* text = e->Attribute(attr);
  if (!text) {
    if (required) c.fail(e, std::string("<") + e->Name() + ">: missing attribute '" + attr + "'");
    return {};
  }
  std::vector<double> out;
  const char* p = text;
  for (;;) {
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == ',') ++p;
    if (!*p) break;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || errno != 0 || !std::isfinite(v) || (*end && *end != ' ' && *end != '\t' && *end != '\n' && *end != ','))
      c.fail(e, std::string("<") + e->Name() + "> attribute '" + attr + "': expected numbers, got '" + text + "'");
    out.push_back(v);
    p = end;
  }
  if (count >= 0 && static_cast<int>(out.size()) != count)
    c.fail(e, std::string("<") + e->Name() + "> attribute '" + attr + "': expected " + std::to_string(count) +
                  " numbers, got " + std::to_string(out.size()));
  return out;
}

double number(const Ctx& c, const tinyxml2::XMLElement* e, const char* attr, bool required, double fallback,
              double lo, double hi) {
  if (!e->Attribute(attr)) {
    if (required) c.fail(e, std::string("<") + e->Name() + ">: missing attribute '" + attr + "'");
    return fallback;
  }
  const double v = numbers(c, e, attr, 1, true)[0];
  if (v < lo || v > hi)
    c.fail(e, std::string("<") + e->Name() + "> attribute '" + attr + "': " + std::to_string(v) + " is outside [" +
                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

bool onOff(const Ctx& c, const tinyxml2::XMLElement* e, const char* attr, bool fallback) {
  const char* t = e->Attribute(attr);
  if (!t) return fallback;
  const std::string s = t;
  if (s == "on" || s == "true") return true;
  if (s == "off" || s == "false") return false;
  c.fail(e, std::string("<") + e->Name() + "> attribute '" + attr + "': expected on|off, got '" + s + "'");
}

void onlyAttributes(const Ctx& c, const tinyxml2::XMLElement* e, std::initializer_list<const char*> allowed) {
  for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
    bool ok = false;
    for (const char* name : allowed) ok = ok || std::string(a->Name()) == name;
    if (!ok) {
      std::string list;
      for (const char* name : allowed) list += (list.empty() ? "" : ", ") + std::string(name);
      c.fail(e, std::string("<") + e->Name() + ">: unknown attribute '" + a->Name() + "' (expected " + list + ")");
    }
  }
}

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

Eigen::Quaterniond rpyQuaternion(double r, double p, double y) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(y, Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Vector3d::UnitY()) *
                            Eigen::AngleAxisd(r, Vector3d::UnitX()));
}

// Why a point cannot be reached by the controlled point, or "" if it may be.
std::string workspaceProblem(const Model& model, const Scenario& sc, const Vector3d& p) {
  try {
    const PumaGeometry g = pumaGeometryFromModel(model);
    if (sc.frame == model.frames[model.tipFrame()].name && sc.offset.isZero()) {
      const double d3 = model.bodies[3].X_PJ.p.z();
      const double L = std::hypot(g.a3, g.d4);
      const double rho = std::hypot(p.x(), p.y());
      if (rho < std::abs(d3) - 1e-9)
        return "it is " + std::to_string(rho) + " m from axis 1, inside the unreachable cylinder of radius d3 = " +
               std::to_string(std::abs(d3)) + " m";
      const double r_arm = std::sqrt(std::max(0.0, rho * rho - d3 * d3));
      const double dist = std::hypot(r_arm, p.z());
      if (dist > g.a2 + L + 1e-9)
        return "it is " + std::to_string(dist) + " m from the shoulder in the arm's plane, beyond the reach " +
               std::to_string(g.a2 + L) + " m";
      if (dist < std::abs(g.a2 - L) - 1e-9)
        return "it is " + std::to_string(dist) + " m from the shoulder, closer than the arm can fold (" +
               std::to_string(std::abs(g.a2 - L)) + " m)";
      return "";
    }
  } catch (const ModelError&) {
  }
  double reach = sc.offset.norm();
  for (const auto& b : model.bodies) reach += b.X_PJ.p.norm();
  for (const auto& f : model.frames) reach += f.X_BF.p.norm();
  if (p.norm() > reach) return "it is " + std::to_string(p.norm()) + " m from the base, beyond the reach bound " + std::to_string(reach) + " m";
  return "";
}

}  // namespace

void makeIdeal(Scenario& sc) {
  sc.friction = false;
  sc.sensors.encoder_counts = 0.0;
  sc.sensors.noise_counts = 0.0;
  sc.sensors.velocity = SensorConfig::Velocity::Exact;
}

double Scenario::nominalDuration() const {
  double T = 0.0;
  for (const auto& m : moves) T += m.duration;
  return T;
}

std::string scenarioDirectory() { return dataDirectory() + "/deploy/scenarios"; }

std::vector<std::string> scenarioNames() {
  std::vector<std::string> names;
  if (DIR* d = opendir(scenarioDirectory().c_str())) {
    while (dirent* e = readdir(d)) {
      std::string n = e->d_name;
      if (n.size() > 4 && n.substr(n.size() - 4) == ".xml") names.push_back(n.substr(0, n.size() - 4));
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

Scenario loadScenario(const std::string& name_or_path) {
  std::string path = name_or_path;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 4 && name_or_path.substr(name_or_path.size() - 4) == ".xml");
  if (!looks_like_path) {
    const auto names = scenarioNames();
    if (std::find(names.begin(), names.end(), name_or_path) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw ScenarioError("unknown scenario '" + name_or_path + "' (valid: " + list + ", or a file path)");
    }
    path = scenarioDirectory() + "/" + name_or_path + ".xml";
  }
  // A device (/dev/zero, /dev/null), a directory or a huge file is refused before it is read.
  if (const std::string no = fileRefusal(path, 1u << 20, "a scenario file"); !no.empty()) throw ScenarioError(no);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseScenario(ss.str(), path);
}

Scenario parseScenario(const std::string& xml, const std::string& file) {
  const Ctx c{file};
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw ScenarioError(file + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML (" + doc.ErrorName() + ")");
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "scenario") c.fail(root, "the root element must be <scenario>");
  onlyAttributes(c, root, {"name"});
  Scenario sc;
  sc.file = file;
  if (!root->Attribute("name")) c.fail(root, "<scenario>: missing attribute 'name'");
  sc.name = root->Attribute("name");
  sc.urdf = defaultUrdfPath();

  const tinyxml2::XMLElement* initial = nullptr;
  const tinyxml2::XMLElement* start = nullptr;
  const tinyxml2::XMLElement* sensors_elem = nullptr;
  std::vector<const tinyxml2::XMLElement*> move_elems;
  for (const auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "description") {
      sc.description = e->GetText() ? e->GetText() : "";
    } else if (tag == "robot") {
      onlyAttributes(c, e, {"urdf"});
      if (!e->Attribute("urdf")) c.fail(e, "<robot>: missing attribute 'urdf'");
      const std::string u = e->Attribute("urdf");
      sc.urdf = u.front() == '/' ? u : directoryOf(file) + "/" + u;
    } else if (tag == "plant") {
      onlyAttributes(c, e, {"dt", "friction", "limits"});
      sc.dt = number(c, e, "dt", false, 1e-3, 1e-5, 1e-2);
      sc.friction = onOff(c, e, "friction", true);
      sc.limits = onOff(c, e, "limits", true);
    } else if (tag == "sensors") {
      onlyAttributes(c, e, {"encoder_counts", "velocity", "bandwidth", "damping", "noise", "seed"});
      SensorConfig& s = sc.sensors;
      s.encoder_counts = number(c, e, "encoder_counts", false, s.encoder_counts, 0.0, 1e9);
      if (const char* v = e->Attribute("velocity"))
        if (!parseVelocity(v, s.velocity))
          c.fail(e, std::string("<sensors> attribute 'velocity': expected estimated|difference|exact, got '") + v + "'");
      s.velocity_bandwidth = number(c, e, "bandwidth", false, s.velocity_bandwidth, 1.0, 1e4);
      sensors_elem = e;
      s.velocity_damping = number(c, e, "damping", false, s.velocity_damping, 0.1, 2.0);
      s.noise_counts = number(c, e, "noise", false, 0.0, 0.0, 1000.0);
      const double seed = number(c, e, "seed", false, 1.0, 0.0, 9007199254740992.0);
      if (seed != std::floor(seed)) c.fail(e, "<sensors> attribute 'seed': expected a whole number");
      s.seed = static_cast<std::uint64_t>(seed);
    } else if (tag == "payload") {
      onlyAttributes(c, e, {"mass", "com"});
      sc.payload_mass = number(c, e, "mass", true, 0.0, 0.0, 100.0);
      const auto pc = numbers(c, e, "com", 3, true);
      sc.payload_com = Vector3d(pc[0], pc[1], pc[2]);
    } else if (tag == "initial") {
      onlyAttributes(c, e, {"q", "qd"});
      initial = e;
    } else if (tag == "start") {
      onlyAttributes(c, e, {"position", "tolerance"});
      start = e;
    } else if (tag == "controlled_point") {
      onlyAttributes(c, e, {"frame", "offset"});
      if (e->Attribute("frame")) sc.frame = e->Attribute("frame");
      if (e->Attribute("offset")) {
        const auto o = numbers(c, e, "offset", 3, true);
        sc.offset = Vector3d(o[0], o[1], o[2]);
      }
    } else if (tag == "regions") {
      onlyAttributes(c, e, {"model", "wrist", "elbow", "shoulder", "hysteresis", "svd", "shoulder_type"});
      if (const char* m = e->Attribute("model"))
        if (!parseSingularityModel(m, sc.regions.model))
          c.fail(e, std::string("<regions> attribute 'model': expected puma|svd, got '") + m + "'");
      sc.regions.wrist = number(c, e, "wrist", false, sc.regions.wrist, 1e-6, 1.0);
      sc.regions.elbow = number(c, e, "elbow", false, sc.regions.elbow, 1e-6, 1.0);
      sc.regions.shoulder = number(c, e, "shoulder", false, sc.regions.shoulder, 1e-6, 1.0);
      sc.regions.hysteresis = number(c, e, "hysteresis", false, 0.0, 0.0, 10.0);
      sc.regions.svd_threshold = number(c, e, "svd", false, sc.regions.svd_threshold, 1e-6, 1.0);
      if (const char* t = e->Attribute("shoulder_type")) {
        if (std::string(t) != "1" && std::string(t) != "2")
          c.fail(e, std::string("<regions> attribute 'shoulder_type': expected 1 or 2, got '") + t + "'");
        sc.regions.shoulder_type = std::string(t) == "2" ? 2 : 1;
      }
    } else if (tag == "move" || tag == "hold") {
      move_elems.push_back(e);
    } else if (tag == "settle") {
      onlyAttributes(c, e, {"duration"});
      sc.settle = number(c, e, "duration", true, 0.0, 0.0, 600.0);
    } else {
      c.fail(e, "unknown element <" + tag + "> in <scenario> (expected description, robot, plant, sensors, payload, initial, start, "
                "controlled_point, regions, move, hold, settle)");
    }
  }
  if (!initial) c.fail(root, "<scenario>: missing element <initial q=\"...\"/>");
  if (sensors_elem && !(sc.sensors.velocity_bandwidth * sc.dt <= 1.0))
    c.fail(sensors_elem, "<sensors> attribute 'bandwidth': " + std::to_string(sc.sensors.velocity_bandwidth) +
                             " rad/s is above 1/dt = " + std::to_string(1.0 / sc.dt) + " rad/s");

  Model model;
  try {
    model = buildModelFromUrdfFile(sc.urdf);
  } catch (const ModelError& e) {
    throw ScenarioError(file + ": robot: " + e.what());
  }
  const int n = model.dof();
  const auto q0 = numbers(c, initial, "q", n, true);
  sc.q0 = VectorX::Zero(n);
  sc.qd0 = VectorX::Zero(n);
  for (int i = 0; i < n; ++i) {
    sc.q0[i] = q0[i];
    if (q0[i] < model.bodies[i].lower || q0[i] > model.bodies[i].upper)
      c.fail(initial, "<initial> attribute 'q': joint " + model.bodies[i].joint_name + " = " + std::to_string(q0[i]) +
                          " rad is outside its limits [" + std::to_string(model.bodies[i].lower) + ", " +
                          std::to_string(model.bodies[i].upper) + "]");
  }
  if (initial->Attribute("qd")) {
    const auto qd0 = numbers(c, initial, "qd", n, true);
    for (int i = 0; i < n; ++i) sc.qd0[i] = qd0[i];
  }
  int frame = -1;
  try {
    frame = model.frameIndex(sc.frame);
  } catch (const ModelError& e) {
    throw ScenarioError(file + ": <controlled_point> attribute 'frame': " + e.what());
  }
  Data data(model);
  const Pose X_WF = framePose(model, data, sc.q0, frame);
  const Vector3d p0 = X_WF * sc.offset;
  if (start) {
    const auto sp = numbers(c, start, "position", 3, true);
    const double tol = number(c, start, "tolerance", false, 1e-4, 0.0, 1.0);
    const Vector3d want(sp[0], sp[1], sp[2]);
    if ((want - p0).norm() > tol) {
      std::ostringstream os;
      os << "<start> attribute 'position': the initial configuration puts the controlled point at (" << p0.x() << ", "
         << p0.y() << ", " << p0.z() << "), " << (want - p0).norm() << " m from the stated start (tolerance " << tol
         << " m)";
      c.fail(start, os.str());
    }
  }
  Eigen::Quaterniond R_prev(X_WF.R);
  Vector3d p_prev = p0;
  for (const auto* e : move_elems) {
    Move m;
    if (std::string(e->Name()) == "hold") {
      onlyAttributes(c, e, {"duration"});
      m.duration = number(c, e, "duration", true, 0.0, 1e-3, 600.0);
      m.position = p_prev;
      m.orientation = R_prev;
    } else {
      onlyAttributes(c, e, {"duration", "position", "orientation", "rpy"});
      m.duration = number(c, e, "duration", true, 0.0, 1e-3, 600.0);
      const auto p = numbers(c, e, "position", 3, true);
      m.position = Vector3d(p[0], p[1], p[2]);
      const std::string why = workspaceProblem(model, sc, m.position);
      if (!why.empty()) {
        std::ostringstream os;
        os << "<move> attribute 'position': the goal (" << p[0] << ", " << p[1] << ", " << p[2]
           << ") is outside the workspace: " << why;
        c.fail(e, os.str());
      }
      const char* o = e->Attribute("orientation");
      if (e->Attribute("rpy")) {
        if (o) c.fail(e, "<move>: give either orientation=\"hold\" or rpy=\"...\", not both");
        const auto r = numbers(c, e, "rpy", 3, true);
        m.orientation = rpyQuaternion(r[0], r[1], r[2]);
      } else if (!o || std::string(o) == "hold") {
        m.orientation = R_prev;
      } else {
        c.fail(e, std::string("<move> attribute 'orientation': expected hold, got '") + o + "'");
      }
    }
    sc.moves.push_back(m);
    p_prev = m.position;
    R_prev = m.orientation;
  }
  if (sc.moves.empty()) c.fail(root, "<scenario>: no <move> or <hold>");
  return sc;
}

}  // namespace singularis
