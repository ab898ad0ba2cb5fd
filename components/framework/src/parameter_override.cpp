#include "singularis/framework/parameter_override.hpp"

#include "access.hpp"
#include "singularis/framework/registry.hpp"

#include <memory>

namespace singularis::framework {
namespace {

std::unique_ptr<Component> construct(const ComponentRegistry& registry, const ComponentSpec& c,
                                     const std::string& file) {
  const ComponentRegistry::Entry* e = registry.find(c.type);
  if (e == nullptr)
    throw OverrideError(file + ": component '" + c.name + "': unknown component type '" + c.type +
                        "' (validate the deployment first)");
  return e->make();
}

std::string describe(const ParameterOverride& o) { return o.component + "." + o.parameter + "=" + o.value; }

}  // namespace

std::vector<ParameterRef> parametersWithRole(const Deployment& deployment, const ComponentRegistry& registry,
                                             ParameterRole role, const std::string& process) {
  std::vector<ParameterRef> out;
  for (const ProcessSpec& p : deployment.processes) {
    if (!process.empty() && p.name != process) continue;
    for (const ComponentSpec& c : p.components) {
      const std::unique_ptr<Component> comp = construct(registry, c, deployment.file);
      for (const ParameterBase* q : comp->parameters())
        if (q->role() == role) out.push_back(ParameterRef{p.name, c.name, c.type, q->name()});
    }
  }
  return out;
}

ParameterOverride parseParameterOverride(const std::string& text) {
  const std::size_t eq = text.find('=');
  const std::size_t dot = eq == std::string::npos ? std::string::npos : text.rfind('.', eq);
  if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == eq)
    throw OverrideError("'" + text + "': expected COMPONENT.PARAMETER=VALUE");
  return ParameterOverride{text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
}

void applyParameterOverride(Deployment& deployment, const ComponentRegistry& registry, const ParameterOverride& o) {
  const std::string where = deployment.file + ": " + describe(o) + ": ";
  ComponentSpec* spec = nullptr;
  const ProcessSpec* process = nullptr;
  std::string names;
  for (ProcessSpec& p : deployment.processes)
    for (ComponentSpec& c : p.components) {
      names += (names.empty() ? "" : ", ") + c.name;
      if (c.name == o.component) {
        spec = &c;
        process = &p;
      }
    }
  if (spec == nullptr) throw OverrideError(where + "no component '" + o.component + "' (its components: " + names + ")");
  const std::unique_ptr<Component> comp = construct(registry, *spec, deployment.file);
  ParameterBase* p = comp->findParameter(o.parameter);
  if (p == nullptr) {
    std::string params;
    for (const ParameterBase* q : comp->parameters()) params += (params.empty() ? "" : ", ") + q->name();
    throw OverrideError(where + "component '" + o.component + "' (" + spec->type + ") has no parameter '" +
                        o.parameter + "' (its parameters: " + (params.empty() ? "none" : params) + ")");
  }
  std::string why;
  if (!p->set(o.value, why))
    throw OverrideError(where + "component '" + o.component + "' parameter '" + o.parameter + "': " + why);
  // The component's own check of its parameter set with the new value (Component::checkParameters),
  // as the validator makes it: what configure would refuse is refused here, before anything starts.
  for (const ParamSetting& s : spec->params)
    if (ParameterBase* q = comp->findParameter(s.name); q != nullptr && s.name != o.parameter) q->set(s.value, why);
  ComponentContext& cc = detail::ComponentAccess::context(*comp);
  cc.name = spec->name;
  cc.type = spec->type;
  cc.process = process->name;
  cc.time_mode = deployment.time_mode;
  cc.period = spec->trigger.kind == TriggerSpec::Kind::kPeriodic ? spec->trigger.period : 0.0;
  cc.base_dir = deployment.base_dir;
  cc.safety = deployment.safety;
  try {
    comp->checkParameters();
  } catch (const std::exception& e) {
    throw OverrideError(where + "component '" + o.component + "': " + e.what());
  }
  for (ParamSetting& s : spec->params)
    if (s.name == o.parameter) {
      s.value = o.value;
      return;
    }
  spec->params.push_back(ParamSetting{o.parameter, o.value, spec->where, spec->where});
}

}  // namespace singularis::framework
