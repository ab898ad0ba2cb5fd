// The Checker, for the deployment as a whole: profile files, plugins, topics, status, liveliness,
// processes, budgets, switch groups, QoS profiles, scheduling and the topic graph.
#include "deployment_external.hpp"
#include "deployment_guard.hpp"
#include "deployment_internal.hpp"
#include "singularis/framework/registry.hpp"
#include "singularis/framework/security.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace singularis::framework::detail {

namespace {

// The framework's own topics between the processes (runtime/barrier.cpp).
bool isReservedTopic(const std::string& name) {
  return name == "singularis/processes" || name == "singularis/heartbeat";
}

}  // namespace

void Checker::run() {
  loadProfiles();
  loadPlugins();
  readDeploymentParameters();
  checkTopics();
  checkStatus();
  checkLiveliness();
  checkProcesses();
  checkBudgets();
  checkSwitchGroups();
  for (ProcessSpec& p : d_.processes)
    for (ComponentSpec& c : p.components) checkComponent(p, c);
  checkDeploymentParametersUsed();
  for (const TopicSpec& t : d_.topics) checkTopicGraph(t);
  detail::checkExternals(d_, profiles_, diag_);
  detail::checkGuards(d_, diag_);
}

void Checker::loadProfiles() {
  for (ProfileFileSpec& f : d_.profile_files)
    if (!profiles_.load(f.path, f.file, f.where, diag_)) profile_file_failed_ = true;
}

void Checker::loadPlugins() {
  for (const PluginDirSpec& p : d_.plugin_dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(p.path, ec))
      diag_.error(p.where, "", "",
                  "plugin directory '" + p.dir + "' (" + p.path + ") " +
                      (std::filesystem::exists(p.path, ec) ? "is not a directory" : "does not exist"));
  }
  for (PluginSpec& p : d_.plugins) {
    std::vector<std::string> tried;
    p.path = ComponentRegistry::resolvePlugin(p.library, d_.base_dir, options_.plugin_path, &tried);
    if (p.path.empty()) {
      diag_.error(p.where, "", "",
                  "plugin '" + p.library + "' not found; looked for: " + joinNames(tried) +
                      " (set SINGULARIS_PLUGIN_PATH, or name the .so by its path)");
      continue;
    }
    using Code = ValidateOptions::PluginCode;
    p.described = options_.plugin_code == Code::kNone ||
                  (options_.plugin_code == Code::kInstalled && !ComponentRegistry::isInstalledPlugin(p.path));
    try {
      if (p.described) {
        registry_.describePlugin(p.path);
      } else if (d_.security.enabled && options_.plugin_code == Code::kLoad) {
        // With security, only what the keystore's CA signed runs (security.hpp, "Plugins").
        const std::string signature = pluginSignaturePath(d_.security.path, p.path);
        registry_.loadPlugin(p.path, signedPluginDigest(d_.security.path, p.path),
                             "that the keystore's CA signed (" + signature + "): if the change is yours, sign it "
                             "again: singularis security sign-plugins " + d_.file);
      } else {
        registry_.loadPlugin(p.path);
      }
    } catch (const PluginError& e) {
      diag_.error(p.where, "", "", e.what());
    } catch (const SecurityError& e) {
      diag_.error(p.where, "", "",
                  "plugin '" + p.path + "' not loaded: the deployment runs with security, and its manifest is not "
                  "signed by the keystore's CA: " + e.what() + " (sign it: singularis security sign-plugins " +
                  d_.file + ")");
    }
  }
}

void Checker::checkTopics() {
  std::map<std::string, const TopicSpec*> seen;
  for (const TopicSpec& t : d_.topics) {
    auto [it, fresh] = seen.emplace(t.name, &t);
    if (!fresh)
      diag_.error(t.where, "", "",
                  "topic '" + t.name + "' declared twice (first at " + it->second->where.str() + ")");
    if (isReservedTopic(t.name))
      diag_.error(t.where, "", "", "topic name '" + t.name + "' is reserved for the framework");
    if (registry_.findTopicType(t.type) == nullptr)
      diag_.error(t.where, "", "",
                  "topic '" + t.name + "': unknown type '" + t.type +
                      "'; known types: " + joinNames(registry_.topicTypeNames()));
  }
}

// A heartbeat every lease/5 faster than 1 ms would load the processes for nothing, and no host
// schedules a normal thread reliably below that.
void Checker::checkLiveliness() {
  if (d_.liveliness.lease && *d_.liveliness.lease < 0.005)
    diag_.error(d_.liveliness.where, "", "",
                "liveliness lease " + std::to_string(*d_.liveliness.lease) +
                    " s is below the smallest lease of 0.005 s (a heartbeat every lease/5)");
}

void Checker::checkStatus() {
  if (!d_.status.enabled) return;
  if (d_.status.period < kMinTriggerPeriod)
    diag_.error(d_.status.period_where, "", "",
                "status period " + formatNumber(d_.status.period) + " s is shorter than the " +
                    formatNumber(kMinTriggerPeriod) + " s a thread woken by the system clock can keep");
  if (isReservedTopic(d_.status.topic))
    diag_.error(d_.status.where, "", "", "topic name '" + d_.status.topic + "' is reserved for the framework");
  if (d_.status.qos.empty()) return;
  checkProfile(d_.status.qos, QosProfiles::Kind::kWriter, d_.status.where, "", "");
  if (d_.findTopic(d_.status.topic) != nullptr)
    diag_.error(d_.status.where, "", "",
                "status topic '" + d_.status.topic + "' is also declared as a component topic");
}

void Checker::checkProcesses() {
  std::map<std::string, SourceLocation> processes, components;
  for (const ProcessSpec& p : d_.processes) {
    auto [it, fresh] = processes.emplace(p.name, p.where);
    if (!fresh)
      diag_.error(p.where, "", "", "process '" + p.name + "' declared twice (first at " + it->second.str() + ")");
    if (!p.participant_profile.empty())
      checkProfile(p.participant_profile, QosProfiles::Kind::kParticipant, p.profile_where, "", "");
    for (const ComponentSpec& c : p.components) {
      auto [ct, cfresh] = components.emplace(c.name, c.where);
      if (!cfresh)
        diag_.error(c.where, c.name, "",
                    "component name used twice in the deployment (first at " + ct->second.str() + ")");
    }
    if (p.scheduling) checkScheduling(*p.scheduling, "", "process '" + p.name + "': ");
  }
}

// Every budget names a component of the deployment (its counters are known only once it ran).
void Checker::checkBudgets() {
  for (const BudgetSpec& b : d_.budgets) {
    if (d_.findComponent(b.component) != nullptr) continue;
    std::vector<std::string> names;
    for (const ProcessSpec& p : d_.processes)
      for (const ComponentSpec& c : p.components) names.push_back(c.name);
    diag_.error(b.where, "", "",
                "budget on component '" + b.component + "', which the deployment does not have; its components: " +
                    joinNames(names));
  }
}

// A switch group is decided by the runtime of the process that hosts it: its members share a
// process. (The controllers may still run in another process than the plant.)
void Checker::checkSwitchGroups() {
  std::map<std::string, std::pair<const ProcessSpec*, const ComponentSpec*>> first;
  for (const ProcessSpec& p : d_.processes)
    for (const ComponentSpec& c : p.components) {
      if (c.group.empty()) continue;
      auto [it, fresh] = first.emplace(c.group, std::make_pair(&p, &c));
      if (!fresh && it->second.first != &p)
        diag_.error(c.where, c.name, "",
                    "switch group '" + c.group + "' spans processes '" + it->second.first->name + "' and '" + p.name +
                        "' (component '" + it->second.second->name + "' at " + it->second.second->where.str() +
                        "); the members of a switch group must run in one process, whose runtime switches them");
    }
}

// Reports a missing profile; true if it exists.
bool Checker::checkProfile(const std::string& name, QosProfiles::Kind kind, const SourceLocation& where,
                           const std::string& component, const std::string& port) {
  if (profiles_.find(name, kind) != nullptr) return true;
  // Known to Fast DDS from elsewhere (FASTRTPS_DEFAULT_PROFILES_FILE)?
  EndpointQos q;
  if ((kind == QosProfiles::Kind::kWriter && profiles_.writerQos(name, q)) ||
      (kind == QosProfiles::Kind::kReader && profiles_.readerQos(name, q)) ||
      (kind == QosProfiles::Kind::kParticipant && profiles_.hasParticipantProfile(name)))
    return true;
  if (profile_file_failed_) return false;  // reported once, as the file that did not load
  std::string msg = std::string("QoS profile '") + name + "' not found among the " + toString(kind) +
                    " profiles of " + joinNames(profiles_.files(), "(no profile file: add <profiles file=...>)");
  const QosProfiles::Kind other =
      kind == QosProfiles::Kind::kWriter ? QosProfiles::Kind::kReader : QosProfiles::Kind::kWriter;
  if (kind != QosProfiles::Kind::kParticipant && profiles_.find(name, other) != nullptr)
    msg += std::string(" (there is a ") + toString(other) + " profile of that name: an " +
           (kind == QosProfiles::Kind::kWriter ? "output needs a data_writer" : "input needs a data_reader") +
           " profile)";
  else if (!profiles_.names(kind).empty())
    msg += "; " + std::string(toString(kind)) + " profiles: " + joinNames(profiles_.names(kind));
  diag_.error(where, component, port, msg);
  return false;
}

// Ranges are the schema's; what is left: combinations. Whether the CPUs exist and the machine
// allows the policy are facts of the host that runs the process (the runtime reports them; a
// CPU this host lacks is only a warning here: the process may run on another host).
void Checker::checkScheduling(const SchedulingSpec& s, const std::string& component, const std::string& process) {
  if (s.policy == "other" && s.priority != 0)
    diag_.error(s.where, component, "",
                process + "priority " + std::to_string(s.priority) +
                    " with policy 'other': a priority needs policy fifo or rr (or leave the priority out)");
  if (s.policy != "other" && s.priority == 0 && s.policy_given)
    diag_.error(s.where, component, "", process + "policy '" + s.policy + "' needs a priority (1..99)");
  const unsigned n = std::thread::hardware_concurrency();
  for (std::size_t i = 0; i < s.cpus.size(); ++i) {
    if (std::find(s.cpus.begin(), s.cpus.begin() + static_cast<long>(i), s.cpus[i]) != s.cpus.begin() + static_cast<long>(i))
      diag_.error(s.where, component, "", process + "CPU " + std::to_string(s.cpus[i]) + " listed twice in cpus");
    if (n > 0 && static_cast<unsigned>(s.cpus[i]) >= n)
      diag_.warning(s.where, component, "",
                    process + "CPU " + std::to_string(s.cpus[i]) + " does not exist on this machine (" + std::to_string(n) +
                        " CPUs): a process that runs here will not get this affinity");
  }
}

std::vector<Deployment::Endpoint> Checker::validEndpoints(const std::string& topic, PortDirection direction) const {
  std::vector<Deployment::Endpoint> v;
  for (const auto& e : d_.endpoints(topic, direction))
    if (invalid_.count(e.binding) == 0) v.push_back(e);
  return v;
}

void Checker::checkTopicGraph(const TopicSpec& t) {
  const auto writers = validEndpoints(t.name, PortDirection::kOutput);
  const auto readers = validEndpoints(t.name, PortDirection::kInput);
  // Any <output> element counts as a writer here: a misnamed port is reported on its own.
  if (d_.endpoints(t.name, PortDirection::kOutput).empty() && !t.external &&
      d_.externalCount(t.name, PortDirection::kOutput) == 0) {
    for (const auto& r : readers)
      diag_.error(r.binding->topic_where, r.component->name, r.binding->port,
                  "input bound to topic '" + t.name +
                      "', which no output of the deployment writes (mark the topic "
                      "external=\"true\", or declare <external topic=\"" + t.name +
                      "\" role=\"writer\" .../>, if a program outside the deployment writes it)");
  }
  bool command = t.command;
  for (const auto& w : writers) command = command || command_ports_.count(w.binding) > 0;
  if (command && writers.size() > 1) checkCommandWriters(t, writers);
  checkQosPairs(t, writers, readers);
}

void Checker::checkCommandWriters(const TopicSpec& t, const std::vector<Deployment::Endpoint>& writers) {
  const auto& first = writers.front();
  bool same_group = !first.component->group.empty();
  for (const auto& w : writers) same_group = same_group && w.component->group == first.component->group;
  if (!same_group) {
    const auto& second = writers[1];
    diag_.error(second.binding->where, second.component->name, second.binding->port,
                "second writer on command topic '" + t.name + "' (the first is component '" + first.component->name +
                    "' port '" + first.binding->port + "' at " + first.binding->where.str() +
                    "); a command topic takes one writer, or a switchable set: components of one group=\"...\" "
                    "with at most one state=\"active\"");
    return;
  }
  const Deployment::Endpoint* active = nullptr;
  for (const auto& w : writers) {
    if (!w.component->start_active) continue;
    if (active != nullptr) {
      diag_.error(w.component->where, w.component->name, w.binding->port,
                  "two active writers on command topic '" + t.name + "' in switch group '" + w.component->group +
                      "' (component '" + active->component->name +
                      "' is active too); declare all but one state=\"inactive\"");
    } else {
      active = &w;
    }
  }
}

void Checker::checkQosPairs(const TopicSpec& t, const std::vector<Deployment::Endpoint>& writers,
                            const std::vector<Deployment::Endpoint>& readers) {
  for (const auto& r : readers) {
    EndpointQos rq;
    if (!profiles_.readerQos(r.binding->qos, rq)) continue;
    for (const auto& w : writers) {
      EndpointQos wq;
      if (!profiles_.writerQos(w.binding->qos, wq)) continue;
      for (const QosIncompatibility& bad : checkCompatibility(wq, rq)) {
        diag_.error(r.binding->qos_where, r.component->name, r.binding->port,
                    "QoS would not match on topic '" + t.name + "': " + bad.policy + ": " + bad.detail +
                        " (reader profile '" + r.binding->qos + "'; writer: component '" + w.component->name +
                        "' port '" + w.binding->port + "' profile '" + w.binding->qos + "' at " +
                        w.binding->qos_where.str() + ")");
      }
    }
  }
}

}  // namespace singularis::framework::detail
