// Deployment files: which processes run which components, how their ports are bound to topics and
// with which QoS profile, and how they are triggered. Parsed, checked against the schema
// (deploy/schema/deployment.xsd, embedded in the library) and validated as a whole before anything
// starts; every problem is reported with file:line:column, component and port.
#pragma once

#include "singularis/framework/component.hpp"
#include "singularis/framework/diagnostics.hpp"
#include "singularis/framework/qos.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace singularis::framework {

class ComponentRegistry;

struct ParamSetting {
  std::string name, value;
  SourceLocation where;        // the <param> element
  SourceLocation value_where;  // its value attribute
};

struct PortBinding {
  PortDirection direction = PortDirection::kInput;  // <input> or <output>
  std::string port, topic, qos;
  SourceLocation where, topic_where, qos_where;
};

// The shortest trigger period a deployment may ask for, s (100 kHz). A periodic component's thread
// is woken by clock_nanosleep; the wake-up latency is about 10 us at best on a PREEMPT_RT kernel
// and 50-100 us on a standard one (measured on the project's VM: docs/framework.md, "Framework
// benchmarks"), so a shorter period can never be kept: every cycle would be a deadline miss and the
// executor would only skip periods (period="1e-9" ran, a 1 kHz plant stepping as fast as it could).
inline constexpr double kMinTriggerPeriod = 1e-5;

struct TriggerSpec {
  enum class Kind { kPeriodic, kData };
  Kind kind = Kind::kPeriodic;
  double period = 0.0;              // s (periodic)
  std::vector<std::string> inputs;  // input ports whose samples of one cycle make it complete (data)
  double deadline = 0.0;            // s; 0: none (a periodic trigger's deadline is its period)
  SourceLocation where;
};

// <scheduling> of a process (every thread of it: the components', the executor's, the middleware's)
// or of a component (its own thread). See components/framework/README.md, "Scheduling".
struct SchedulingSpec {
  int priority = 0;             // 1..99 with policy fifo or rr; 0: the policy is left as it is
  std::string policy = "fifo";  // "fifo", "rr" or "other"
  bool policy_given = false;    // the policy attribute is written (fifo or rr then needs a priority)
  std::vector<int> cpus;        // CPU affinity; empty: left as it is
  // Process only: mlockall(MCL_CURRENT | MCL_FUTURE), then this much heap and stack touched once
  // (and the heap kept: no trimming, no mmap'ed allocations) so that the cycles do not page-fault.
  bool lock_memory = false;
  std::size_t prefault_heap = 0;   // bytes
  std::size_t prefault_stack = 0;  // bytes
  SourceLocation where;
};

// "fifo priority 80 cpus 0 1 lock_memory": what a <scheduling> asks for, for messages.
std::string describeScheduling(const SchedulingSpec& s);

// <budget>: checked against the final report (Component::counters()) by singularis deploy: the
// counter of the component, divided by the counter `per` of the same component if given, must not
// exceed `max` (components/framework/include/singularis/framework/budget.hpp).
struct BudgetSpec {
  std::string component, counter, per;
  double max = 0.0;
  SourceLocation where;
};

struct ComponentSpec {
  std::string type, name;
  std::string group;         // switch group: several writers of one command topic may share it
  bool start_active = true;  // state="inactive": configured and connected but not activated
  TriggerSpec trigger;
  std::optional<SchedulingSpec> scheduling;
  std::vector<ParamSetting> params;
  std::vector<PortBinding> bindings;
  SourceLocation where;
  SourceLocation type_where;
};

struct ProcessSpec {
  std::string name;
  std::string participant_profile;  // empty: Fast DDS defaults
  // "dedicated": a thread per component; "shared": the data-triggered components share one thread
  // that runs them in declaration order (periodic components, and components with a <scheduling>
  // of their own, keep their own thread: runsOnSharedExecutor).
  std::string executor = "dedicated";
  // Applied by Runtime::start() to the thread calling it and every thread the process already has,
  // before any DDS entity exists, so that every thread created afterwards inherits it.
  std::optional<SchedulingSpec> scheduling;
  std::vector<ComponentSpec> components;
  SourceLocation where;
  SourceLocation profile_where;  // its participant_profile attribute
};

// Whether `component` of `process` runs on the process's shared executor thread: a data-triggered
// component of a process with executor="shared" that asks for no scheduling of its own (a
// component with <scheduling> gets a thread of its own, with that scheduling).
bool runsOnSharedExecutor(const ProcessSpec& process, const ComponentSpec& component);

struct TopicSpec {
  std::string name, type;
  bool command = false;   // a command path: one writer (or one switchable set)
  bool external = false;  // also written or read by programs outside the deployment
  SourceLocation where;
};

// <external topic="t" role="reader|writer" count="N" qos="profile" name="..."/>: N endpoints of
// programs outside the deployment on a topic. Readers: every writer of the topic waits for them
// before the first cycle. Writers: every reader of the topic waits for them and accepts their
// samples (deployment_external.cpp checks that no component writes the topic).
struct ExternalSpec {
  std::string topic;
  PortDirection role = PortDirection::kInput;  // kInput: outside readers, kOutput: outside writers
  int count = 1;
  std::string qos;   // the profile whose QoS the outsider must offer (writer) or request (reader)
  std::string name;  // who it is, for messages ("" if not said)
  SourceLocation where, topic_where, count_where, qos_where;
  // "1 external writer 'cyclone controller' (deploy.xml:9:3, QoS of profile 'lockstep_command':
  // RELIABLE, VOLATILE, ...)": the profile's matching policies as Fast DDS parsed them (once its
  // file is loaded: validation, the runtime).
  std::string describe() const;
};

// <operator participant="NAME"/> or <operator guid_prefix="01.0f.…"/>: a participant outside the
// deployment whose switch requests (and, with load="true", load requests) the deployment's
// services answer; every other request from outside the deployment is refused and counted
// (runtime/operators.hpp). Names and prefixes are what the participant announces: without
// <security> they can be forged (docs/security.md).
struct OperatorSpec {
  std::string participant;                // the DDS participant name ("" if by prefix)
  std::array<std::uint8_t, 12> prefix{};  // the GUID prefix (when has_prefix)
  bool has_prefix = false;
  bool load = false;  // may load components too
  SourceLocation where;
  // "participant 'singularis/operator' (deploy.xml:12:3)", or "GUID prefix 01.0f.… (…)".
  std::string describe() const;
};

struct PluginSpec {
  std::string library;  // as written
  std::string path;     // resolved (empty if not found)
  SourceLocation where;
  // Validation registered its types from its manifest without loading it (ValidateOptions::plugin_code).
  bool described = false;
};

// <plugin_dir path="..."/>: a directory from which `singularis switch --load --library` may take a
// library into the running deployment (no other undeclared library is accepted).
struct PluginDirSpec {
  std::string dir;   // as written
  std::string path;  // resolved against the deployment's directory, then realpath (as written if absent)
  SourceLocation where;
};

struct ProfileFileSpec {
  std::string file;  // as written
  std::string path;  // resolved against the deployment's directory
  SourceLocation where;
};

struct StatusSpec {
  bool enabled = false;
  std::string topic = "singularis/status";
  double period = 1.0;  // s
  SourceLocation period_where;
  std::string qos;      // writer profile; empty: Fast DDS defaults
  SourceLocation where;
};

// Supervision of a deployment's processes (<liveliness lease=".."/>): every process announces
// itself every lease/5 on singularis/heartbeat; a process not heard from for `lease` is declared
// failed (dead, stopped or unreachable) by every other, and a process that was itself not
// scheduled for longer than `lease` (stopped, starved) fails with that reason. A stall shorter
// than the lease is survived. Deployments of one process have nothing to supervise.
struct LivelinessSpec {
  std::optional<double> lease;  // s, as written; leaseFor() gives the default
  SourceLocation where;
  // The bound: the written lease, else 0.25 s. A process of the normal scheduler on a loaded
  // 2-core machine was seen not running for 65 ms, so 0.05 s declared healthy processes failed
  // (CI, 1 run in 2); a real-time-scheduled deployment on a host of its own can state tens of ms.
  double leaseFor(TimeMode) const { return lease ? *lease : 0.25; }
};

// <security keystore="DIR"/>: DDS Security (authentication, access control, encryption) for every
// participant of the deployment and of its tools, with the keystore `singularis security init`
// made for it (singularis/framework/security.hpp, docs/security.md).
struct SecuritySpec {
  bool enabled = false;
  std::string keystore;  // as written
  std::string path;      // resolved against the deployment's directory
  SourceLocation where;
};

struct Deployment {
  std::string file;      // as given
  std::string base_dir;  // its directory (absolute)
  std::string name;
  int domain = 0;
  TimeMode time_mode = TimeMode::kLockstep;
  std::optional<double> duration;  // s
  double match_timeout = 10.0;     // s to wait for every writer and reader to match
  // s that a process may take to stop (its components' cleanup, its DDS entities): a process
  // still stopping then exits at once with a failure (deploy), a child still running is killed
  // (the supervisor, a few seconds later).
  double stop_timeout = 10.0;
  std::vector<ProfileFileSpec> profile_files;
  std::vector<PluginSpec> plugins;
  std::vector<PluginDirSpec> plugin_dirs;
  // Deployment-wide parameters (<param> under <deployment>): after validation, every component that
  // declares the parameter deployment-wide and does not set it has it in its own params as well.
  std::vector<ParamSetting> params;
  std::vector<TopicSpec> topics;
  std::vector<ExternalSpec> externals;
  std::vector<ProcessSpec> processes;
  StatusSpec status;
  LivelinessSpec liveliness;
  double livelinessLease() const { return liveliness.leaseFor(time_mode); }
  std::vector<BudgetSpec> budgets;
  SecuritySpec security;
  std::vector<OperatorSpec> operators;
  SafetyLimits safety;           // <safety>, or its defaults
  SourceLocation safety_where;   // the <safety> element (file only if none)

  const TopicSpec* findTopic(const std::string& name) const;
  const ProcessSpec* findProcess(const std::string& name) const;
  // The component and the process that runs it.
  const ComponentSpec* findComponent(const std::string& name, const ProcessSpec** process = nullptr) const;
  // Every binding of a topic in the whole deployment, with its component.
  struct Endpoint {
    const ProcessSpec* process;
    const ComponentSpec* component;
    const PortBinding* binding;
  };
  std::vector<Endpoint> endpoints(const std::string& topic, PortDirection direction) const;
  // The <external> endpoints of a topic in one role (kOutput: writers), and how many they are.
  std::vector<const ExternalSpec*> externalsOf(const std::string& topic, PortDirection role) const;
  int externalCount(const std::string& topic, PortDirection role) const;
};

struct ValidateOptions {
  // Searched for <plugin library="X"> before SINGULARIS_PLUGIN_PATH and the framework's directory.
  std::vector<std::string> plugin_path;
  // Overrides the file's domain.
  std::optional<int> domain;
  // What of the deployment's plugins validation may run (registry.hpp):
  enum class PluginCode {
    kLoad,       // load each (ComponentRegistry::loadPlugin): what a run needs
    kInstalled,  // load those of the installation (isInstalledPlugin), describe the others
    kNone,       // describe each from its manifest: nothing of any plugin runs
  };
  PluginCode plugin_code = PluginCode::kLoad;
};

struct ValidationResult {
  Deployment deployment;  // as far as it could be read
  QosProfiles profiles;   // the profile files it names, loaded into Fast DDS
  Diagnostics diagnostics;
  bool ok() const { return !diagnostics.hasErrors(); }
};

// Reads and validates a deployment file: well-formed XML, the schema (unknown elements and
// attributes, bad values), then the whole graph: plugins load; component types, parameters and
// ports exist; parameter values parse and are in range; each binding's topic is declared with the
// port's type; every required input is bound and has a writer; a command topic has one writer
// (or one switchable set); QoS profiles exist with the right kind and every writer/reader pair on
// a topic would match; triggers name inputs. The plugins named by the file are loaded into
// `registry` (so that a runtime can use it afterwards).
ValidationResult validateDeployment(const std::string& path, ComponentRegistry& registry,
                                    const ValidateOptions& options = {});

// The same for a text in memory; `path` is used in messages and as the base for relative paths.
ValidationResult validateDeploymentText(const std::string& text, const std::string& path, ComponentRegistry& registry,
                                        const ValidateOptions& options = {});

// The deployment schema (XSD) text, as embedded at build time.
const std::string& deploymentSchema();

}  // namespace singularis::framework
