// What the parts of deployment validation share: readModel (deployment_read.cpp), the Checker
// (deployment_check.cpp, deployment_check_component.cpp) and their helpers. Internal to the framework.
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/qos.hpp"
#include "singularis/framework/registry.hpp"
#include "xml_document.hpp"

#include <limits.h>
#include <stdlib.h>

#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace singularis::framework::detail {

inline std::string absolutePath(const std::string& path) {
  char buf[PATH_MAX];
  if (::realpath(path.c_str(), buf) != nullptr) return buf;
  return path;
}

inline std::string joinNames(const std::vector<std::string>& names, const char* none = "(none)") {
  if (names.empty()) return none;
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

inline std::string formatNumber(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The model of the file (the schema has been checked, so every value has the right form).
void readModel(const XmlDocument& doc, Deployment& d);

// The validation of a deployment against the component registry: every error names file, line and
// field.
class Checker {
 public:
  Checker(Deployment& d, QosProfiles& profiles, ComponentRegistry& registry, const ValidateOptions& options,
          Diagnostics& diag)
      : d_(d), profiles_(profiles), registry_(registry), options_(options), diag_(diag) {}
  void run();

 private:
  // deployment_check.cpp: profile files, plugins, topics, status, liveliness, processes, budgets,
  // switch groups, QoS profiles, scheduling and the topic graph (writers, readers, QoS pairs).
  void loadProfiles();
  void loadPlugins();
  void checkTopics();
  void checkLiveliness();
  void checkStatus();
  void checkProcesses();
  void checkBudgets();
  void checkSwitchGroups();
  bool checkProfile(const std::string& name, QosProfiles::Kind kind, const SourceLocation& where,
                    const std::string& component, const std::string& port);
  void checkScheduling(const SchedulingSpec& s, const std::string& component, const std::string& process);
  std::vector<Deployment::Endpoint> validEndpoints(const std::string& topic, PortDirection direction) const;
  void checkTopicGraph(const TopicSpec& t);
  void checkCommandWriters(const TopicSpec& t, const std::vector<Deployment::Endpoint>& writers);
  void checkQosPairs(const TopicSpec& t, const std::vector<Deployment::Endpoint>& writers,
                     const std::vector<Deployment::Endpoint>& readers);

  // deployment_check_component.cpp: each component against its type (parameters, the
  // deployment-wide ones, port bindings, data-sharing, trigger).
  void checkComponent(const ProcessSpec& p, ComponentSpec& c);

  // A deployment-wide parameter: its first explicit value (the deployment's own, else the first
  // component that sets it).
  struct WideValue {
    std::string value;
    SourceLocation where;
    std::string who;                       // "the deployment" or "component 'NAME'"
    const ParamSetting* setting = nullptr;  // the <param> under <deployment>; null: a component's
  };

  void readDeploymentParameters();
  bool sameValue(const ParameterBase& p, const std::string& a, const std::string& b) const;
  void checkDeploymentWide(ComponentSpec& c, Component& comp);
  void checkDeploymentParametersUsed();
  void checkParameters(ComponentSpec& c, Component& comp);
  void checkParameterSet(const ProcessSpec& p, const ComponentSpec& c, Component& comp);
  void checkResultFiles(const ComponentSpec& c, const Component& comp);
  void checkBudgetCounters(const ComponentSpec& c, const Component& comp);
  void checkBindings(const ComponentSpec& c, Component& comp);
  void checkDataSharing(const ComponentSpec& c, const PortBinding& b, const PortBase& port);
  void checkTrigger(const ComponentSpec& c, const Component& comp);

  Deployment& d_;
  QosProfiles& profiles_;
  // A profile file did not load: the profiles it would define are not reported missing one by one
  // (one error per cause: the file's).
  bool profile_file_failed_ = false;
  ComponentRegistry& registry_;
  const ValidateOptions& options_;
  Diagnostics& diag_;
  std::set<const PortBinding*> command_ports_;
  std::set<const PortBinding*> invalid_;  // reported already: left out of the topic graph
  std::map<std::string, WideValue> wide_;    // deployment-wide parameters by name
  std::set<std::string> wide_declared_;      // names declared deployment-wide by some component
  std::set<std::string> reported_wide_;      // "name\nmessage" of the deployment's <param>s refused
};

}  // namespace singularis::framework::detail
