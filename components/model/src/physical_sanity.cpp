#include "physical_sanity.hpp"

#include "singularis/model/model.hpp"
#include "singularis/model/physical_limits.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace singularis::detail {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The first child <tag name="NAME"> of <robot>, and a child of it (null when absent).
const tinyxml2::XMLElement* named(const tinyxml2::XMLDocument& doc, const char* tag, const std::string& name) {
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  for (const auto* e = robot ? robot->FirstChildElement(tag) : nullptr; e; e = e->NextSiblingElement(tag))
    if (const char* n = e->Attribute("name"); n && name == n) return e;
  return nullptr;
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* e, const char* tag) {
  return e ? e->FirstChildElement(tag) : nullptr;
}

// A number as the file writes it: urdfdom reads "nan" as 0 and "1e999" zeroes the whole inertia,
// so the checks read the attribute's own text (a decimal number; anything else reads as NaN). `parsed`: urdfdom's value, used when the
// attribute is absent. Text that is not a number reads as NaN.
struct Number {
  double value;
  std::string text;
};
Number number(const tinyxml2::XMLElement* e, const char* attr, double parsed) {
  const char* t = e ? e->Attribute(attr) : nullptr;
  if (t == nullptr) return {parsed, num(parsed)};
  // Decimal numbers only: strtod also reads hexadecimal, "inf" and "nan", which urdfdom does not.
  for (const char* c = t; *c; ++c)
    if (!std::strchr("0123456789+-.eE \t\n", *c)) return {std::nan(""), t};
  char* end = nullptr;
  double v = std::strtod(t, &end);
  while (end && (*end == ' ' || *end == '\t' || *end == '\n')) ++end;
  if (end == t || (end && *end != '\0')) v = std::nan("");
  std::string text = t;
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return {v, text};
}

// The n numbers of a space-separated attribute (xyz="0 0 0.4"), each read as number() does (NaN
// when not a decimal number; a missing attribute is zeros, as urdfdom reads it); false when the
// attribute does not hold exactly n words.
bool numbers(const tinyxml2::XMLElement* e, const char* attr, int n, double* out, std::string& text) {
  const char* t = e ? e->Attribute(attr) : nullptr;
  for (int k = 0; k < n; ++k) out[k] = 0.0;
  text = t ? t : "";
  if (t == nullptr) return true;
  std::istringstream in(t);
  std::string word;
  int k = 0;
  while (in >> word) {
    if (k == n) return false;
    bool decimal = !word.empty();
    for (char c : word) decimal = decimal && std::strchr("0123456789+-.eE", c) != nullptr;
    char* end = nullptr;
    const double v = decimal ? std::strtod(word.c_str(), &end) : std::nan("");
    out[k++] = decimal && end && *end == '\0' ? v : std::nan("");
  }
  return k == n;
}

// The <singularis:triangle_inequality_waived reason=...> of a link: its reason, or "" when none.
std::string triangleWaiver(const tinyxml2::XMLElement* link) {
  for (const auto* e = link ? link->FirstChildElement() : nullptr; e; e = e->NextSiblingElement()) {
    const char* n = e->Name();
    const char* colon = n ? std::strchr(n, ':') : nullptr;
    if (colon && std::strcmp(colon + 1, "triangle_inequality_waived") == 0 &&
        std::string(n, colon) == "singularis") {
      const char* reason = e->Attribute("reason");
      return reason ? reason : "";
    }
  }
  return "";
}

class Refusal {
 public:
  explicit Refusal(const std::string& src) : src_(src) {}
  [[noreturn]] void operator()(const tinyxml2::XMLElement* at, const std::string& what) const {
    throw ModelError(src_ + (at ? ":" + std::to_string(at->GetLineNum()) : std::string()) + ": " + what);
  }

 private:
  const std::string& src_;
};

// An <origin xyz rpy> (of a joint or an inertial): finite, every offset within kMaxOffset.
void checkOrigin(const tinyxml2::XMLElement* origin, const std::string& who, const Refusal& fail) {
  if (origin == nullptr) return;
  double v[3];
  std::string text;
  for (const char* attr : {"xyz", "rpy"}) {
    if (!numbers(origin, attr, 3, v, text))
      fail(origin, who + "<origin> " + attr + " '" + text + "': expected three numbers");
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(v[k]))
        fail(origin, who + "<origin> " + attr + " '" + text + "': expected finite decimal numbers");
  }
  numbers(origin, "xyz", 3, v, text);
  for (int k = 0; k < 3; ++k)
    if (std::abs(v[k]) > physical::kMaxOffset)
      fail(origin, who + "<origin> xyz '" + text + "': an offset of " + num(v[k]) + " m, expected at most " +
                       num(physical::kMaxOffset) + " m in each coordinate (no arm link is that long)");
}

void checkLink(const urdf::Link& link, const tinyxml2::XMLDocument& doc, const Refusal& fail) {
  if (!link.inertial) return;  // a massless frame
  const urdf::Inertial& in = *link.inertial;
  const auto* e_link = named(doc, "link", link.name);
  const auto* e_inertial = child(e_link, "inertial");
  const auto* e_mass = child(e_inertial, "mass");
  const auto* e_inertia = child(e_inertial, "inertia");
  const std::string who = "link '" + link.name + "': ";
  const Number mass = number(e_mass, "value", in.mass);
  if (!(std::isfinite(mass.value) && mass.value > 0.0))
    fail(e_mass ? e_mass : e_inertial,
         who + "<mass> value " + mass.text + ": expected a finite number > 0 kg (a link without mass has no <inertial>)");
  if (mass.value < physical::kMinLinkMass || mass.value > physical::kMaxLinkMass)
    fail(e_mass ? e_mass : e_inertial,
         who + "<mass> value " + mass.text + ": expected a link mass in [" + num(physical::kMinLinkMass) + ", " +
             num(physical::kMaxLinkMass) + "] kg (no arm link is lighter than a gram or heavier than 10 t)");
  checkOrigin(child(e_inertial, "origin"), who + "<inertial> ", fail);
  const double parsed[6] = {in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz};
  const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
  Number v[6];
  for (int k = 0; k < 6; ++k) {
    v[k] = number(e_inertia, names[k], parsed[k]);
    if (!std::isfinite(v[k].value))
      fail(e_inertia ? e_inertia : e_inertial,
           who + "<inertia> " + names[k] + " " + v[k].text + ": expected a finite number (kg m^2)");
  }
  std::string given = "<inertia> (";
  for (int k = 0; k < 6; ++k) given += std::string(k ? ", " : "") + names[k] + " " + v[k].text;
  given += ")";
  Matrix3d I;
  I << v[0].value, v[1].value, v[2].value, v[1].value, v[3].value, v[4].value, v[2].value, v[4].value, v[5].value;
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(I, Eigen::EigenvaluesOnly);
  const Vector3d m = eig.eigenvalues();  // ascending
  const std::string moments = "principal moments " + num(m[0]) + ", " + num(m[1]) + ", " + num(m[2]) + " kg m^2";
  if (!(m[0] > 0.0))
    fail(e_inertia ? e_inertia : e_inertial, who + given + " is not positive definite (" + moments + "): expected every principal moment > 0");
  // Radii of gyration sqrt(I / m) within [0.1 mm, 10 m] (physical_limits.hpp).
  const double r_min = std::sqrt(m[0] / mass.value), r_max = std::sqrt(m[2] / mass.value);
  if (r_max > physical::kMaxGyrationRadius || r_min < physical::kMinGyrationRadius)
    fail(e_inertia ? e_inertia : e_inertial,
         who + given + " with mass " + mass.text + " kg: radii of gyration " + num(r_min) + " to " + num(r_max) +
             " m (" + moments + "), expected each in [" + num(physical::kMinGyrationRadius) + ", " +
             num(physical::kMaxGyrationRadius) + "] m: moments at most m * 100 m^2, at least m * 1e-8 m^2");
  // The largest moment is the only one that can exceed the sum of the other two.
  if (m[2] > m[0] + m[1] + kTriangleTolerance * m.sum() && triangleWaiver(e_link).empty())
    fail(e_inertia ? e_inertia : e_inertial,
         who + given + " violates the triangle inequality (" + moments + ": " + num(m[2]) + " > " + num(m[0]) + " + " +
             num(m[1]) + "): no rigid body has these moments; expected each at most the sum of the other two");
}

void checkJoint(const urdf::Joint& joint, const tinyxml2::XMLDocument& doc, const Refusal& fail) {
  const auto* e_joint = named(doc, "joint", joint.name);
  if (joint.parent_link_name == joint.child_link_name)
    fail(e_joint, "joint '" + joint.name + "': its parent and its child are the same link '" + joint.child_link_name +
                      "': a joint connects two links");
  checkOrigin(child(e_joint, "origin"), "joint '" + joint.name + "': ", fail);
  if (!joint.limits) return;
  const urdf::JointLimits& l = *joint.limits;
  const auto* e_limit = child(e_joint, "limit");
  const std::string who = "joint '" + joint.name + "': <limit> ";
  const auto given = [&](const char* attr) { return e_limit != nullptr && e_limit->Attribute(attr) != nullptr; };
  const Number lower = number(e_limit, "lower", l.lower), upper = number(e_limit, "upper", l.upper);
  if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::PRISMATIC) {
    if (!std::isfinite(lower.value)) fail(e_limit, who + "lower " + lower.text + ": expected a finite number");
    if (!std::isfinite(upper.value)) fail(e_limit, who + "upper " + upper.text + ": expected a finite number");
    if (lower.value > upper.value)
      fail(e_limit, who + "lower " + lower.text + " > upper " + upper.text + ": expected lower <= upper");
    if (joint.type == urdf::Joint::REVOLUTE &&
        (std::abs(lower.value) > physical::kMaxJointAngle || std::abs(upper.value) > physical::kMaxJointAngle))
      fail(e_limit, who + "lower " + lower.text + ", upper " + upper.text + ": expected angles within +-" +
                        num(physical::kMaxJointAngle) + " rad (16 turns)");
  }
  // urdfdom reads a missing effort or velocity as 0; only a given one is checked.
  const Number effort = number(e_limit, "effort", l.effort), velocity = number(e_limit, "velocity", l.velocity);
  if (given("effort") && !(std::isfinite(effort.value) && effort.value > 0.0))
    fail(e_limit, who + "effort " + effort.text + ": expected a finite number > 0 (N m or N)");
  if (given("velocity") && !(std::isfinite(velocity.value) && velocity.value > 0.0))
    fail(e_limit, who + "velocity " + velocity.text + ": expected a finite number > 0 (rad/s or m/s)");
  if (given("effort") && effort.value > physical::kMaxEffort)
    fail(e_limit, who + "effort " + effort.text + ": expected at most " + num(physical::kMaxEffort) +
                      " N m (the largest arms' base joints deliver a few 1e4 N m)");
  if (given("velocity") && velocity.value > physical::kMaxJointVelocity)
    fail(e_limit, who + "velocity " + velocity.text + ": expected at most " + num(physical::kMaxJointVelocity) +
                      " rad/s (arm joints turn at 1-10 rad/s)");
}

}  // namespace

void checkPhysicalSanity(const urdf::ModelInterface& model, const tinyxml2::XMLDocument& doc, const std::string& src) {
  const Refusal fail(src);
  // In file order, so that the first problem of the file is the one reported.
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  for (const auto* e = robot ? robot->FirstChildElement() : nullptr; e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (!name) continue;
    if (std::strcmp(e->Name(), "link") == 0) {
      if (const auto link = model.getLink(name)) checkLink(*link, doc, fail);
    } else if (std::strcmp(e->Name(), "joint") == 0) {
      if (const auto joint = model.getJoint(name)) checkJoint(*joint, doc, fail);
    }
  }
}

}  // namespace singularis::detail
