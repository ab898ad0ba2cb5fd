// <operator> and <safety> of a deployment file: reading them into the model and checking them.
// (Who may ask the switch and load services: runtime/operators.hpp; what the safety limits mean:
// the plant's monitor, docs/plant.md.)
#include "deployment_guard.hpp"

#include <cstdio>
#include <cstdlib>

namespace singularis::framework {

std::string OperatorSpec::describe() const {
  std::string who;
  if (has_prefix) {
    char b[4];
    who = "GUID prefix ";
    for (std::size_t i = 0; i < prefix.size(); ++i) {
      std::snprintf(b, sizeof b, "%02x", prefix[i]);
      who += (i ? "." : "") + std::string(b);
    }
  } else {
    who = "participant '" + participant + "'";
  }
  return who + (load ? " (switch and load, " : " (switch, ") + where.str() + ")";
}

namespace detail {

namespace {

bool parsePrefix(const std::string& text, std::array<std::uint8_t, 12>& out) {
  // The schema has checked the form: 12 pairs of hexadecimal digits separated by dots.
  if (text.size() != 12 * 3 - 1) return false;
  for (std::size_t i = 0; i < 12; ++i) {
    const std::string pair = text.substr(i * 3, 2);
    char* end = nullptr;
    const long v = std::strtol(pair.c_str(), &end, 16);
    if (end != pair.c_str() + 2) return false;
    out[i] = static_cast<std::uint8_t>(v);
  }
  return true;
}

bool isTrue(const std::string& v) { return v == "true" || v == "1"; }

}  // namespace

void readGuards(const XmlDocument& doc, Deployment& d, Diagnostics& diag) {
  for (const xmlNode* e : children(doc.root(), "operator")) {
    OperatorSpec o;
    bool has_name = false, has_prefix = false;
    o.participant = attribute(e, "participant", &has_name);
    const std::string prefix = attribute(e, "guid_prefix", &has_prefix);
    o.has_prefix = has_prefix && parsePrefix(prefix, o.prefix);
    o.load = isTrue(attribute(e, "load"));
    o.where = doc.where(e);
    // (The schema cannot say "exactly one of two attributes".)
    if (has_name == has_prefix) {
      diag.error(o.where, "", "",
                 has_name ? "<operator> gives both participant and guid_prefix: give one"
                          : "<operator> names no one: give participant=\"NAME\" (the DDS participant name of the "
                            "client; singularis switch is 'singularis/operator') or guid_prefix=\"01.0f.…\" (12 bytes)");
      continue;
    }
    if (has_prefix) o.participant.clear();
    d.operators.push_back(std::move(o));
  }
  d.safety_where = SourceLocation{d.file, 0, 0};
  for (const xmlNode* e : children(doc.root(), "safety")) {
    SafetyLimits& s = d.safety;
    d.safety_where = doc.where(e);
    bool has = false;
    const std::string monitor = attribute(e, "monitor", &has);
    if (has)
      s.monitor = monitor == "off" ? SafetyLimits::Monitor::kOff
                                   : monitor == "report" ? SafetyLimits::Monitor::kReport : SafetyLimits::Monitor::kOn;
    const struct {
      const char* name;
      double* value;
    } fields[] = {{"saturation_time", &s.saturation_time}, {"share", &s.share}, {"torque_ratio", &s.torque_ratio},
                  {"torque_time", &s.torque_time},         {"tracking_error", &s.tracking_error},
                  {"tracking_time", &s.tracking_time},     {"hold_time", &s.hold_time}};
    for (const auto& f : fields) {
      const std::string v = attribute(e, f.name, &has);
      if (has) *f.value = std::strtod(v.c_str(), nullptr);
    }
  }
}

void checkGuards(const Deployment& d, Diagnostics& diag) {
  bool groups = false;
  for (const ProcessSpec& p : d.processes)
    for (const ComponentSpec& c : p.components) groups = groups || !c.group.empty();
  for (std::size_t i = 0; i < d.operators.size(); ++i) {
    const OperatorSpec& o = d.operators[i];
    for (const ProcessSpec& p : d.processes)
      if (!o.has_prefix && o.participant == "singularis/" + d.name + "/" + p.name)
        diag.error(o.where, "", "",
                   "<operator participant=\"" + o.participant + "\"> is the participant of the deployment's own process '" +
                       p.name + "', which is answered anyway: an operator is a client outside the deployment");
    for (std::size_t j = 0; j < i; ++j) {
      const OperatorSpec& q = d.operators[j];
      if (q.has_prefix == o.has_prefix && (o.has_prefix ? q.prefix == o.prefix : q.participant == o.participant))
        diag.error(o.where, "", "", "operator declared twice (first at " + q.where.str() + ")");
    }
  }
  if (!d.operators.empty() && !groups)
    diag.warning(d.operators.front().where, "", "",
                 "the deployment declares operators but has no switch group: there is no switch or load service "
                 "to answer them");
}

}  // namespace detail

}  // namespace singularis::framework
