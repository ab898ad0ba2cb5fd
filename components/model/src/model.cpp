#include "singularis/model/model.hpp"

#include "physical_sanity.hpp"
#include "singularis/model/physical_limits.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace singularis {
namespace {

// Captures urdfdom's console_bridge messages so that a refusal can be reported on one line.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

Matrix3d skewSquare(const Vector3d& x) {  // S(x) = (x.x) I - x x^T
  return x.squaredNorm() * Matrix3d::Identity() - x * x.transpose();
}

Pose toPose(const urdf::Pose& u) {
  Pose X;
  X.p = Vector3d(u.position.x, u.position.y, u.position.z);
  X.R = Eigen::Quaterniond(u.rotation.w, u.rotation.x, u.rotation.y, u.rotation.z).normalized().toRotationMatrix();
  return X;
}

// Adds the inertial of a URDF link, given in frame L with X_BL its pose in body B, to body.
void lumpInertial(Body& body, const urdf::Link& link, const Pose& X_BL) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  const Pose X_BI = X_BL * toPose(in.origin);
  Matrix3d I_I;
  I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  body.addInertia(in.mass, X_BI.p, X_BI.R * I_I * X_BI.R.transpose());
  body.has_inertial = true;
}

bool parseStrictDouble(const char* text, double& out) {
  if (text == nullptr || *text == '\0') return false;
  // Decimal numbers only: strtod also reads hexadecimal ("0x10"), which no URDF reader does.
  for (const char* c = text; *c; ++c)
    if (!std::strchr("0123456789+-.eE \t\n", *c)) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\n')) ++end;
  return errno == 0 && end && *end == '\0' && std::isfinite(out);
}

// Local name of an element, without a namespace prefix ("drake:gear_ratio" -> "gear_ratio").
std::string localName(const char* name) {
  std::string s(name ? name : "");
  const auto colon = s.find(':');
  return colon == std::string::npos ? s : s.substr(colon + 1);
}

std::string prefixOf(const char* name) {
  std::string s(name ? name : "");
  const auto colon = s.find(':');
  return colon == std::string::npos ? std::string() : s.substr(0, colon);
}

// Reads <transmission> elements: per joint name, the motor data. Throws with file:line.
std::map<std::string, Motor> parseTransmissions(const tinyxml2::XMLDocument& doc, const std::string& src) {
  std::map<std::string, Motor> motors;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) return motors;
  auto fail = [&](const tinyxml2::XMLElement* e, const std::string& what) {
    throw ModelError(src + ":" + std::to_string(e->GetLineNum()) + ": " + what);
  };
  auto number = [&](const tinyxml2::XMLElement* e, const char* attr) {
    double v = 0.0;
    if (!parseStrictDouble(e->Attribute(attr), v))
      fail(e, std::string("<") + e->Name() + "> attribute '" + attr + "': expected a finite number, got '" +
                  (e->Attribute(attr) ? e->Attribute(attr) : "(missing)") + "'");
    return v;
  };
  for (const auto* t = robot->FirstChildElement("transmission"); t; t = t->NextSiblingElement("transmission")) {
    const auto* joint = t->FirstChildElement("joint");
    if (!joint || !joint->Attribute("name")) fail(t, "<transmission> without <joint name=...>");
    const std::string jname = joint->Attribute("name");
    const auto* act = t->FirstChildElement("actuator");
    if (!act) fail(t, "<transmission> for joint '" + jname + "' has no <actuator>");
    Motor m;
    bool have_ratio = false;
    for (const auto* e = act->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string ln = localName(e->Name()), pre = prefixOf(e->Name());
      if (ln == "mechanicalReduction" && pre.empty()) {
        if (!have_ratio) {
          double v = 0.0;
          if (!parseStrictDouble(e->GetText(), v)) fail(e, "<mechanicalReduction>: expected a finite number");
          m.gear_ratio = v;
        }
      } else if (ln == "gear_ratio" && pre == "drake") {
        m.gear_ratio = number(e, "value");
        have_ratio = true;
      } else if (ln == "rotor_inertia" && pre == "drake") {
        m.rotor_inertia = number(e, "value");
        if (m.rotor_inertia < 0) fail(e, "drake:rotor_inertia: expected a value >= 0");
      } else if (ln == "viscous_friction" && pre == "singularis") {
        m.viscous = number(e, "value");
        if (m.viscous < 0) fail(e, "singularis:viscous_friction: expected a value >= 0");
      } else if (ln == "coulomb_friction" && pre == "singularis") {
        m.coulomb_positive = number(e, "positive");
        m.coulomb_negative = number(e, "negative");
        if (m.coulomb_positive < 0 || m.coulomb_negative > 0)
          fail(e, "singularis:coulomb_friction: expected positive >= 0 and negative <= 0");
      }
    }
    if (m.gear_ratio == 0.0) fail(act, "actuator of joint '" + jname + "': gear ratio must not be 0");
    // The ranges of physical_limits.hpp.
    const auto range = [&](double v, double lo, double hi, const std::string& what, const std::string& why) {
      if (std::abs(v) >= lo && std::abs(v) <= hi) return;
      std::ostringstream msg;
      msg << "actuator of joint '" << jname << "': " << what << " " << v << ": expected a magnitude in [" << lo << ", "
          << hi << "] (" << why << ")";
      fail(act, msg.str());
    };
    range(m.gear_ratio, physical::kMinGearRatio, physical::kMaxGearRatio, "gear ratio",
          "direct drive is 1, the highest arm gear ratios are about 1000");
    range(m.rotor_inertia, 0.0, physical::kMaxRotorInertia, "rotor inertia (kg m^2)", "a 10 kW servo's rotor is 1e-2");
    range(m.viscous, 0.0, physical::kMaxMotorViscous, "viscous friction (N m s/rad, motor side)", "beyond any servo motor");
    range(std::max(m.coulomb_positive, -m.coulomb_negative), 0.0, physical::kMaxMotorCoulomb,
          "Coulomb friction (N m, motor side)", "beyond any servo motor");
    if (motors.count(jname)) fail(t, "joint '" + jname + "' has two transmissions");
    motors[jname] = m;
  }
  return motors;
}

}  // namespace

void Body::addInertia(double m2, const Vector3d& c2, const Matrix3d& I2) {
  const double m1 = mass, m = m1 + m2;
  const Vector3d c = m > 0.0 ? Vector3d((m1 * com + m2 * c2) / m) : com;
  inertia_com = inertia_com + m1 * skewSquare(com - c) + I2 + m2 * skewSquare(c2 - c);
  mass = m;
  com = c;
}

int Model::frameIndex(const std::string& frame_name) const {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].name == frame_name) return static_cast<int>(i);
  std::string valid;
  for (const auto& f : frames) valid += (valid.empty() ? "" : ", ") + f.name;
  throw ModelError("model '" + name + "': no frame named '" + frame_name + "' (frames: " + valid + ")");
}

VectorX Model::armature() const {
  VectorX a(dof());
  for (int i = 0; i < dof(); ++i) a[i] = bodies[i].motor.armature();
  return a;
}

VectorX Model::effortLimits() const {
  VectorX e(dof());
  for (int i = 0; i < dof(); ++i) e[i] = bodies[i].effort;
  return e;
}

Model buildModelFromUrdfString(const std::string& xml, const std::string& src) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw ModelError(src + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML (" + doc.ErrorName() + ")");
  }
  if (!doc.FirstChildElement("robot")) throw ModelError(src + ": not a URDF: the root element must be <robot>");

  CaptureHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_model) {
    std::string why = capture.first_error.empty() ? "urdfdom refused the file" : capture.first_error;
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    for (char& ch : why)
      if (ch == '\n') ch = ' ';
    throw ModelError(src + ": invalid URDF: " + why);
  }

  detail::checkPhysicalSanity(*urdf_model, doc, src);
  const auto motors = parseTransmissions(doc, src);

  Model model;
  model.name = urdf_model->getName();
  model.source = src;
  urdf::LinkConstSharedPtr link = urdf_model->getRoot();
  if (!link) throw ModelError(src + ": URDF has no root link");
  model.base_link = link->name;
  model.frames.push_back({link->name, -1, Pose{}});

  int body = -1;     // body the current link is attached to (-1: base)
  Pose X_BL;         // current link frame in that body
  for (;;) {
    if (link->child_joints.empty()) break;
    if (link->child_joints.size() > 1) {
      std::string names;
      for (const auto& j : link->child_joints) names += (names.empty() ? "" : ", ") + j->name;
      throw ModelError(src + ": link '" + link->name + "' has " + std::to_string(link->child_joints.size()) +
                       " child joints (" + names + "): not a serial chain");
    }
    const urdf::JointSharedPtr joint = link->child_joints.front();
    const urdf::LinkConstSharedPtr child = urdf_model->getLink(joint->child_link_name);
    const Pose X_BJ = X_BL * toPose(joint->parent_to_joint_origin_transform);
    switch (joint->type) {
      case urdf::Joint::FIXED:
        X_BL = X_BJ;
        if (body >= 0) lumpInertial(model.bodies[body], *child, X_BL);
        model.frames.push_back({child->name, body, X_BL});
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: {
        if (model.dof() >= kMaxDof)
          throw ModelError(src + ": joint '" + joint->name + "': more than " + std::to_string(kMaxDof) +
                           " moving joints are not supported");
        Body b;
        b.link_name = child->name;
        b.joint_name = joint->name;
        b.X_PJ = X_BJ;
        Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!(axis.norm() > 1e-12))
          throw ModelError(src + ": joint '" + joint->name + "': axis must be a non-zero vector");
        b.axis = axis.normalized();
        if (joint->type == urdf::Joint::REVOLUTE && joint->limits) {
          b.lower = joint->limits->lower;
          b.upper = joint->limits->upper;
        } else {
          b.lower = -std::numeric_limits<double>::infinity();
          b.upper = std::numeric_limits<double>::infinity();
        }
        if (joint->limits) {
          b.effort = joint->limits->effort;
          b.velocity = joint->limits->velocity;
        }
        const auto m = motors.find(joint->name);
        if (m != motors.end()) b.motor = m->second;
        model.bodies.push_back(b);
        body = model.dof() - 1;
        X_BL = Pose{};
        lumpInertial(model.bodies[body], *child, X_BL);
        model.frames.push_back({child->name, body, X_BL});
        break;
      }
      default: {
        static const char* names[] = {"unknown", "revolute", "continuous", "prismatic", "floating", "planar", "fixed"};
        const int t = static_cast<int>(joint->type);
        throw ModelError(src + ": joint '" + joint->name + "': type '" + (t >= 0 && t <= 6 ? names[t] : "?") +
                         "' is not supported (expected revolute, continuous or fixed)");
      }
    }
    link = child;
  }
  for (const auto& [jname, motor] : motors) {
    bool found = false;
    for (const auto& b : model.bodies) found = found || b.joint_name == jname;
    if (!found) throw ModelError(src + ": a <transmission> names joint '" + jname + "', which is not a moving joint of the chain");
  }
  if (model.dof() == 0) throw ModelError(src + ": the chain has no moving joint");
  return model;
}

std::string fileRefusal(const std::string& path, std::uintmax_t max_bytes, const char* what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};  // opening it says so
  if (!std::filesystem::is_regular_file(path, ec)) return path + ": not a regular file (" + what + " was expected)";
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    return path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) + " " + what +
           " may have";
  return {};
}

Model buildModelFromUrdfFile(const std::string& path) {
  // A device (/dev/zero), a directory or a huge file is refused before it is read.
  if (const std::string no = fileRefusal(path, 32u << 20, "a URDF file"); !no.empty()) throw ModelError(no);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open URDF file");
  std::stringstream ss;
  ss << in.rdbuf();
  return buildModelFromUrdfString(ss.str(), path);
}

}  // namespace singularis
