// The Deployment model's lookups and the entry points of validation (validateDeploymentText,
// validateDeployment); reading is in deployment_read.cpp, checking in deployment_check*.cpp.
#include "singularis/framework/deployment.hpp"

#include "deployment_guard.hpp"
#include "deployment_internal.hpp"
#include "xml_document.hpp"

#include <string>
#include <vector>

namespace singularis::framework {

std::string describeScheduling(const SchedulingSpec& s) {
  std::string t;
  if (s.priority > 0 || s.policy == "other") t = s.policy;
  if (s.priority > 0) t += " priority " + std::to_string(s.priority);
  if (!s.cpus.empty()) {
    t += t.empty() ? "cpus" : " cpus";
    for (int c : s.cpus) t += " " + std::to_string(c);
  }
  if (s.lock_memory) t += t.empty() ? "lock_memory" : " lock_memory";
  return t.empty() ? "nothing" : t;
}

bool runsOnSharedExecutor(const ProcessSpec& process, const ComponentSpec& component) {
  return process.executor == "shared" && component.trigger.kind == TriggerSpec::Kind::kData && !component.scheduling;
}

// deploy/schema/deployment.xsd, embedded at build time (schema_text.cpp).
extern const char* const kDeploymentSchemaText;

const std::string& deploymentSchema() {
  static const std::string text(kDeploymentSchemaText);
  return text;
}

const TopicSpec* Deployment::findTopic(const std::string& name) const {
  for (const TopicSpec& t : topics)
    if (t.name == name) return &t;
  return nullptr;
}

const ProcessSpec* Deployment::findProcess(const std::string& name) const {
  for (const ProcessSpec& p : processes)
    if (p.name == name) return &p;
  return nullptr;
}

const ComponentSpec* Deployment::findComponent(const std::string& name, const ProcessSpec** process) const {
  for (const ProcessSpec& p : processes)
    for (const ComponentSpec& c : p.components)
      if (c.name == name) {
        if (process) *process = &p;
        return &c;
      }
  return nullptr;
}

std::vector<Deployment::Endpoint> Deployment::endpoints(const std::string& topic, PortDirection direction) const {
  std::vector<Endpoint> out;
  for (const ProcessSpec& p : processes)
    for (const ComponentSpec& c : p.components)
      for (const PortBinding& b : c.bindings)
        if (b.topic == topic && b.direction == direction) out.push_back({&p, &c, &b});
  return out;
}

namespace {

using detail::XmlDocument;
using detail::Checker;
using detail::absolutePath;
using detail::readModel;

std::string directoryOf(const std::string& path) {
  const std::string abs = absolutePath(path);
  const std::size_t slash = abs.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : abs.substr(0, slash);
}

}  // namespace

ValidationResult validateDeploymentText(const std::string& text, const std::string& path, ComponentRegistry& registry,
                                        const ValidateOptions& options) {
  ValidationResult r;
  Deployment& d = r.deployment;
  d.file = path;
  d.base_dir = directoryOf(path);
  XmlDocument doc;
  if (!doc.parse(text, path, r.diagnostics)) return r;
  if (!doc.validate(deploymentSchema(), r.diagnostics)) return r;
  readModel(doc, d);
  detail::readGuards(doc, d, r.diagnostics);
  if (options.domain) d.domain = *options.domain;
  Checker(d, r.profiles, registry, options, r.diagnostics).run();
  return r;
}

ValidationResult validateDeployment(const std::string& path, ComponentRegistry& registry,
                                    const ValidateOptions& options) {
  std::string text, why;
  if (!detail::readConfigFile(path, detail::kMaxConfigFileBytes, text, why)) {
    ValidationResult r;
    r.deployment.file = path;
    r.diagnostics.error({path, 0, 0}, "", "",
                        why == "cannot be read" ? "cannot read the deployment file" : "the deployment file " + why);
    return r;
  }
  return validateDeploymentText(text, path, registry, options);
}

}  // namespace singularis::framework
