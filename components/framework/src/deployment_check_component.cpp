// The Checker, for each component against its type: its parameters (and the deployment-wide
// ones), its port bindings (topic, type, QoS profile, data-sharing) and its trigger.
#include "singularis/framework/data_paths.hpp"
#include "access.hpp"
#include "singularis/framework/atomic_file.hpp"
#include "singularis/framework/budget.hpp"
#include "deployment_internal.hpp"
#include "singularis/framework/registry.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace singularis::framework::detail {

namespace {

std::string describePort(const PortBase& p) {
  return p.name() + " (" + toString(p.direction()) + " " + p.type().name + ")";
}

std::string describeParameter(const ParameterBase& p) {
  std::string s = p.name() + " (" + toString(p.kind());
  s += p.required() ? ", required" : ", default " + p.defaultText();
  return s + ")";
}

}  // namespace

void Checker::checkComponent(const ProcessSpec& p, ComponentSpec& c) {
  const ComponentRegistry::Entry* entry = registry_.find(c.type);
  if (entry == nullptr) {
    diag_.error(c.type_where, c.name, "",
                "unknown component type '" + c.type + "'; known types: " + joinNames(registry_.typeNames()) +
                    (d_.plugins.empty() ? " (no <plugin> is named)" : ""));
    return;
  }
  std::unique_ptr<Component> comp;
  try {
    comp = entry->make();
  } catch (const std::exception& e) {
    diag_.error(c.where, c.name, "", "constructing type '" + c.type + "' failed: " + e.what());
    return;
  }
  if (!comp) {
    diag_.error(c.where, c.name, "", "the factory of type '" + c.type + "' returned nothing");
    return;
  }
  const std::size_t errors = diag_.errorCount();
  checkParameters(c, *comp);
  if (diag_.errorCount() == errors) checkParameterSet(p, c, *comp);
  checkResultFiles(c, *comp);
  checkBudgetCounters(c, *comp);
  checkBindings(c, *comp);
  checkTrigger(c, *comp);
  if (c.scheduling) checkScheduling(*c.scheduling, c.name, "");
}

void Checker::readDeploymentParameters() {
  for (const ParamSetting& s : d_.params) {
    auto [it, fresh] = wide_.emplace(s.name, WideValue{s.value, s.value_where, "the deployment", &s});
    if (!fresh) diag_.parameterError(s.where, "", s.name, "set twice under <deployment> (first at " + it->second.where.str() + ")");
  }
}

// Two values of a string parameter name the same thing: the same text, or (file parameters) the
// same existing file relative to the deployment's directory.
bool Checker::sameValue(const ParameterBase& p, const std::string& a, const std::string& b) const {
  if (a == b) return true;
  if (p.kind() != ParameterKind::kString || a.empty() || b.empty()) return false;
  const auto resolve = [&](const std::string& v) {
    return std::filesystem::path(resolveDataPath(d_.base_dir, v));
  };
  std::error_code ec;
  return std::filesystem::equivalent(resolve(a), resolve(b), ec) && !ec;
}

// Deployment-wide parameters of one component: its own setting must agree with the deployment's
// and with every other component's; an unset one takes the deployment's value (added to the
// component's params, so that the runtime and every reader of the deployment see it).
void Checker::checkDeploymentWide(ComponentSpec& c, Component& comp) {
  for (ParameterBase* p : comp.parameters()) {
    if (!p->deploymentWide()) continue;
    const ParamSetting* own = nullptr;
    for (const ParamSetting& s : c.params)
      if (s.name == p->name()) own = &s;
    auto it = wide_.find(p->name());
    if (own != nullptr) {
      if (it == wide_.end()) {
        wide_.emplace(p->name(), WideValue{own->value, own->value_where, "component '" + c.name + "'", nullptr});
      } else if (!sameValue(*p, own->value, it->second.value)) {
        diag_.parameterError(own->value_where, c.name, p->name(),
                             "'" + own->value + "' disagrees with '" + it->second.value + "' set by " + it->second.who +
                                 " at " + it->second.where.str() +
                                 ": a deployment-wide parameter has one value; set it once under <deployment>");
      }
      continue;
    }
    if (it == wide_.end() || it->second.setting == nullptr) continue;
    std::string why;
    if (!p->set(it->second.value, why)) {
      diag_.parameterError(it->second.where, c.name, p->name(), std::string(toString(p->kind())) + " value " + why);
      continue;
    }
    c.params.push_back(*it->second.setting);
  }
}

void Checker::checkDeploymentParametersUsed() {
  for (const ParamSetting& s : d_.params) {
    const auto it = wide_.find(s.name);
    // (A repeated setting is reported already; a name some component declares is used.)
    if (it == wide_.end() || it->second.setting != &s || wide_declared_.count(s.name) > 0) continue;
    const std::set<std::string>& names = wide_declared_;
    diag_.parameterError(s.where, "", s.name,
                         "no component of the deployment declares a deployment-wide parameter '" + s.name + "'" +
                             (names.empty() ? std::string(" (none declares any)")
                                            : "; the deployment-wide parameters of its components: " +
                                                  joinNames(std::vector<std::string>(names.begin(), names.end()))));
  }
}

void Checker::checkParameters(ComponentSpec& c, Component& comp) {
  std::map<std::string, SourceLocation> seen;
  for (const ParamSetting& s : c.params) {
    ParameterBase* p = comp.findParameter(s.name);
    if (p == nullptr) {
      std::vector<std::string> names;
      for (const ParameterBase* q : comp.parameters()) names.push_back(describeParameter(*q));
      diag_.parameterError(s.where, c.name, s.name,
                           "unknown parameter of type '" + c.type + "'; its parameters: " + joinNames(names));
      continue;
    }
    auto [it, fresh] = seen.emplace(s.name, s.where);
    if (!fresh) {
      diag_.parameterError(s.where, c.name, s.name, "set twice (first at " + it->second.str() + ")");
      continue;
    }
    std::string why;
    if (!p->set(s.value, why))
      diag_.parameterError(s.value_where, c.name, s.name, std::string(toString(p->kind())) + " value " + why);
  }
  for (const ParameterBase* p : comp.parameters())
    if (p->deploymentWide()) wide_declared_.insert(p->name());
  checkDeploymentWide(c, comp);
  for (const ParameterBase* p : comp.parameters())
    if (p->required() && !p->isSet())
      diag_.parameterError(
          c.where, c.name, p->name(),
          std::string("required ") + toString(p->kind()) + " parameter is not set (" + p->description() + ")");
}

// The component's own check of its parameter set (Component::checkParameters), with the context
// the runtime would give it. An error about a deployment-wide parameter set under <deployment>
// is reported once, at that <param>, not once per component.
void Checker::checkParameterSet(const ProcessSpec& p, const ComponentSpec& c, Component& comp) {
  ComponentContext& cc = detail::ComponentAccess::context(comp);
  cc.name = c.name;
  cc.type = c.type;
  cc.process = p.name;
  cc.time_mode = d_.time_mode;
  cc.period = c.trigger.kind == TriggerSpec::Kind::kPeriodic ? c.trigger.period : 0.0;
  cc.base_dir = d_.base_dir;
  cc.safety = d_.safety;
  try {
    comp.checkParameters();
  } catch (const ParameterError& e) {
    const ParamSetting* own = nullptr;
    for (const ParamSetting& s : c.params)
      if (s.name == e.parameter()) own = &s;
    const auto wide = wide_.find(e.parameter());
    // (a component given the deployment's value holds a copy of its <param>)
    if (own != nullptr && wide != wide_.end() && wide->second.setting != nullptr &&
        own->where.str() == wide->second.setting->where.str()) {
      if (reported_wide_.insert(e.parameter() + '\n' + e.message()).second)
        diag_.parameterError(own->value_where, "", e.parameter(), e.message());
    } else {
      diag_.parameterError(own != nullptr ? own->value_where : c.where, c.name, e.parameter(), e.message());
    }
  } catch (const std::exception& e) {
    diag_.error(c.where, c.name, "", e.what());
  }
}

// A <budget> on this component names a counter it declares (Component::declareCounter) or one of
// the runtime's figures: a misspelt counter is found now, not at the end of the run.
void Checker::checkBudgetCounters(const ComponentSpec& c, const Component& comp) {
  for (const BudgetSpec& b : d_.budgets) {
    if (b.component != c.name) continue;
    std::vector<std::string> known = runtimeCounterNames();
    for (const CounterSpec& k : comp.declaredCounters()) known.push_back(k.name);
    for (const auto& [attr, name] : {std::pair<const char*, const std::string*>{"counter", &b.counter}, {"per", &b.per}}) {
      if (name->empty() || std::find(known.begin(), known.end(), *name) != known.end()) continue;
      diag_.error(b.where, c.name, "",
                  std::string("budget ") + attr + " '" + *name + "': component '" + c.name + "' (" + c.type +
                      ") has no such counter; its counters: " + joinNames(known));
    }
  }
}

// A result file (ParameterRole::kResultFile) is an output: it may not be a device, a directory or
// in a directory that does not exist (atomic_file.hpp), found before the run, not at its end.
void Checker::checkResultFiles(const ComponentSpec& c, const Component& comp) {
  for (const ParameterBase* p : comp.parameters()) {
    if (p->role() != ParameterRole::kResultFile || p->valueText().empty()) continue;
    const std::string& v = p->valueText();
    const std::string path = v[0] == '/' || d_.base_dir.empty() ? v : d_.base_dir + "/" + v;
    try {
      checkOutputFile(path);
    } catch (const OutputFileError& e) {
      const ParamSetting* own = nullptr;
      for (const ParamSetting& s : c.params)
        if (s.name == p->name()) own = &s;
      diag_.parameterError(own != nullptr ? own->value_where : c.where, c.name, p->name(),
                           std::string("result file: ") + e.what());
    }
  }
}

void Checker::checkBindings(const ComponentSpec& c, Component& comp) {
  std::vector<std::string> ports;
  for (const PortBase* p : comp.ports()) ports.push_back(describePort(*p));
  std::map<std::string, SourceLocation> bound;
  for (const PortBinding& b : c.bindings) {
    PortBase* port = comp.findPort(b.port);
    const char* element = b.direction == PortDirection::kInput ? "<input>" : "<output>";
    if (port == nullptr) {
      diag_.error(b.where, c.name, b.port, "no such port in type '" + c.type + "'; its ports: " + joinNames(ports));
      invalid_.insert(&b);
      continue;
    }
    if (port->direction() != b.direction) {
      diag_.error(b.where, c.name, b.port,
                  std::string("is an ") + toString(port->direction()) + " port but is bound with " + element);
      invalid_.insert(&b);
      continue;
    }
    auto [it, fresh] = bound.emplace(b.port, b.where);
    if (!fresh) {
      diag_.error(b.where, c.name, b.port, "bound twice (first at " + it->second.str() + "); a port takes one topic");
      invalid_.insert(&b);
      continue;
    }
    const TopicSpec* topic = d_.findTopic(b.topic);
    if (topic == nullptr) {
      std::vector<std::string> names;
      for (const TopicSpec& t : d_.topics) names.push_back(t.name);
      diag_.error(b.topic_where, c.name, b.port,
                  "topic '" + b.topic + "' is not declared; declared topics: " + joinNames(names));
    } else if (const TopicType* tt = registry_.findTopicType(topic->type); tt != nullptr && tt->dds_name != port->type().dds_name) {
      diag_.error(
          b.topic_where, c.name, b.port,
          "bound to topic '" + b.topic + "' of type " + tt->name + ", but the port's type is " + port->type().name);
    }
    const QosProfiles::Kind kind =
        b.direction == PortDirection::kInput ? QosProfiles::Kind::kReader : QosProfiles::Kind::kWriter;
    if (checkProfile(b.qos, kind, b.qos_where, c.name, b.port)) checkDataSharing(c, b, *port);
    if (port->options().command) command_ports_.insert(&b);
  }
  for (const PortBase* p : comp.ports()) {
    if (p->direction() == PortDirection::kInput && !p->options().optional && bound.count(p->name()) == 0)
      diag_.error(c.where, c.name, p->name(),
                  "input of type " + p->type().name + " is not bound to a topic (add <input port=\"" + p->name() +
                      "\" topic=... qos=.../>)");
  }
}

void Checker::checkDataSharing(const ComponentSpec& c, const PortBinding& b, const PortBase& port) {
  EndpointQos q;
  const bool ok =
      b.direction == PortDirection::kInput ? profiles_.readerQos(b.qos, q) : profiles_.writerQos(b.qos, q);
  if (!ok || q.data_sharing != EndpointQos::DataSharing::kOn) return;
  if (!port.type().bounded)
    diag_.error(b.qos_where, c.name, b.port,
                "QoS profile '" + b.qos + "' forces data-sharing (ON), which needs a bounded type; " +
                    port.type().name + " is not bounded");
  if (!q.preallocated_memory)
    diag_.error(b.qos_where, c.name, b.port,
                "QoS profile '" + b.qos +
                    "' forces data-sharing (ON), which needs historyMemoryPolicy PREALLOCATED or "
                    "PREALLOCATED_WITH_REALLOC");
}

void Checker::checkTrigger(const ComponentSpec& c, const Component& comp) {
  const TriggerSpec& t = c.trigger;
  if (t.period > 0.0 && !t.inputs.empty()) {
    diag_.error(t.where, c.name, "", "a trigger has either a period or inputs, not both");
    return;
  }
  if (t.period <= 0.0 && t.inputs.empty()) {
    diag_.error(t.where, c.name, "", "the trigger needs a period (s) or the inputs that make a cycle complete");
    return;
  }
  if (t.period > 0.0 && t.period < kMinTriggerPeriod) {
    diag_.error(t.where, c.name, "",
                "period " + formatNumber(t.period) + " s is shorter than the " + formatNumber(kMinTriggerPeriod) +
                    " s a thread woken by the system clock can keep (clock_nanosleep wakes up 10-100 us late)");
    return;
  }
  std::set<std::string> seen;
  for (const std::string& name : t.inputs) {
    const PortBase* p = comp.findPort(name);
    if (!seen.insert(name).second) {
      diag_.error(t.where, c.name, name, "named twice in the trigger's inputs");
      continue;
    }
    if (p == nullptr || p->direction() != PortDirection::kInput) {
      std::vector<std::string> inputs;
      for (const PortBase* q : comp.ports())
        if (q->direction() == PortDirection::kInput) inputs.push_back(q->name());
      diag_.error(t.where, c.name, name,
                  std::string("the trigger names ") + (p ? "an output" : "no such input") + "; inputs of type '" +
                      c.type + "': " + joinNames(inputs));
      continue;
    }
    bool bound = false;
    for (const PortBinding& b : c.bindings) bound = bound || (b.port == name && b.direction == PortDirection::kInput);
    // (a required input that is unbound is already reported by checkBindings)
    if (!bound && p->options().optional)
      diag_.error(t.where, c.name, name, "trigger input is not bound to a topic: the component would never run");
  }
}

}  // namespace singularis::framework::detail
