// Running one process of a deployment: the framework side of every component.
//
// The runtime owns every DDS entity of the process: one DomainParticipant (with the process's
// participant profile), one Publisher and one Subscriber, one Topic per topic used, and one
// DataWriter or DataReader per port binding, created with create_datawriter_with_profile /
// create_datareader_with_profile and the binding's profile name. All of them are created, and
// matched with every writer and reader the deployment declares on their topics, before the first
// cycle. Each component then runs in its own thread:
//
//  * periodic trigger: clock_nanosleep to absolute deadlines (epoch + k * period); before each
//    update the thread takes every sample its readers hold, until none remain, into the ports'
//    rings and selects the newest;
//  * data trigger: the thread waits on a DDS WaitSet (data-available conditions of its readers);
//    it takes every sample until none remain and runs update() for the oldest cycle k for which
//    every trigger input holds a sample stamped k (cycles are processed in order; a cycle that
//    can no longer complete is counted as missed).
//
// No DDS listener is used, so no DDS thread runs component code or copies into component state.
// Lifecycle transitions requested while running (activate, deactivate) are applied by the
// component's thread at a cycle boundary: before the first cycle >= the requested one.
//
// Switch groups (components with group="..." in one process, normally the controllers writing one
// command topic, exactly one of them active): requestSwitch() (and the switch service, the same
// call behind the DDS topics singularis/switch/request and /reply) validates a switch off the
// real-time threads, runs the incoming member's onActivate() there, and then posts the switch in
// one atomic word per group. The first member thread to start a cycle after that fixes the switch
// cycle k: the first cycle that no member has started yet. Every member decides, at the start of
// each cycle c, who is active at c from that word alone (c >= k: the incoming member, else the
// outgoing one), so the outgoing member computes every cycle before k and the incoming one every
// cycle from k on: one command per cycle, never zero, never two, with no lock on the cycle path.
//
// Runtime is a facade: the objects that own the DDS entities, the threads, the switch groups, the
// services, the loader and the status publisher are in src/runtime/ (their dependency order is in
// src/runtime/context.hpp and components/framework/README.md).
#pragma once

#include "singularis/framework/deployment.hpp"
#include "singularis/framework/registry.hpp"

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace singularis::framework {

// A failure while starting: the message names the process, component and port at fault.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RuntimeOptions {
  std::optional<int> domain;    // overrides the deployment's domain
  double match_timeout = -1.0;  // s; < 0: the deployment's match_timeout
  // CLOCK_MONOTONIC time of cycle 0 for periodic triggers, ns; 0: the moment start() activates.
  // (Processes of one deployment on one host can share an epoch so their cycles line up.)
  std::int64_t epoch_ns = 0;
  // Fail start() when the machine refuses a <scheduling> of the process (policy, priority, CPU
  // affinity, memory locking) or of a component (default: warn, naming the process or component,
  // what was asked and errno's text, and go on: the deployment's budgets catch the overload).
  bool strict_scheduling = false;
  // Seconds of deployment time (cycle time: simulated in lockstep, since the epoch in realtime)
  // after which no component runs a cycle; overrides the deployment's `duration`. 0: no limit.
  std::optional<double> duration;
  // Readers outside the deployment that every writer must match before the first cycle (a
  // recorder started with the deployment: singularis deploy --record), on top of the declared ones.
  int extra_readers = 0;
  // Polled while start() waits for the other processes: true stops the start (a signal arrived).
  std::function<bool()> cancelled;
  // Where warnings are written (default std::cerr).
  std::ostream* log = nullptr;
  // Lockstep: wait() reports kError when no component of the process has run a cycle for this
  // long after the first one (a cycle that never completes, e.g. a command that never comes,
  // would otherwise hang the run). < 0: 30 s in lockstep, off in realtime; 0: off.
  double stall_timeout = -1.0;
};

// A switch between members of switch groups (Runtime::requestSwitch).
struct SwitchSpec {
  std::vector<std::string> activate;    // members to make active (one per group)
  std::vector<std::string> deactivate;  // members to make inactive: each must be the active member of
                                        // a group in which another member is activated
  bool strict = true;                   // all or nothing; false: do what can be done
  double timeout = 2.0;                 // s to wait for the group's threads to apply it
};

struct SwitchOutcome {
  bool done = false;                                // the whole request was done
  std::vector<std::string> activated, deactivated;  // what was done
  std::uint64_t requested_cycle = 0;  // the last cycle the group had started when the switch was posted
  std::uint64_t effective_cycle = 0;  // the incoming member's first cycle (the first group switched)
  double latency = 0.0;               // s, from the request's arrival to the start of that cycle's update
  std::string reason;                 // why (part of) it was refused; empty when done
};

// Loading a component into the running process (Runtime::loadComponent).
struct LoadOutcome {
  bool done = false;      // loaded, configured, connected and inactive in its switch group
  std::string component;  // its name (when the fragment could be read)
  std::string reason;     // why it was refused (nothing changed); empty when done
};

// One switch that was made.
struct SwitchRecord {
  std::string group, from, to;
  std::uint64_t requested_cycle = 0, effective_cycle = 0;
  double latency = 0.0;  // s, see SwitchOutcome
};

// A switch group of the process: who is active, since when, how many switches.
struct SwitchGroupReport {
  std::string name, active;
  std::uint64_t active_since_cycle = 0;
  std::uint64_t switches = 0;
};

// Switch and load requests the process's services refused because their sender is neither one of
// the deployment's participants nor a declared <operator> (or an operator without load="true"
// asked to load): who sent them and what they asked, with how many of each.
struct RefusedRequest {
  std::string who;   // "participant 'intruder' (guid 01.0f.…)"
  std::string what;  // "load of component 'evil' (type 'osc_controller') into process 'control'"
  std::string why;   // "not an operator of deployment 'controller-swap'", "load is off"
  std::uint64_t count = 0;
};

// What a component did, for the end-of-run report and the status topic. Times in s.
struct ComponentReport {
  std::string name, type, process;
  LifecycleState state = LifecycleState::kUnconfigured;
  std::uint64_t cycles = 0;
  double exec_median = 0.0, exec_p99 = 0.0, exec_max = 0.0;
  double jitter_median = 0.0, jitter_p99 = 0.0, jitter_max = 0.0;
  std::uint64_t deadline_misses = 0, missed_cycles = 0, update_errors = 0;
  std::uint64_t writes = 0, write_failures = 0;
  std::uint64_t samples_received = 0, samples_overwritten = 0;
  // Samples its DDS inputs refused: written by a participant outside the deployment on a topic the
  // deployment writes (components/framework/README.md, "Who may write").
  std::uint64_t foreign_samples = 0;
  std::uint64_t last_cycle = 0;
  std::uint64_t activations = 0;
  std::string group;                    // switch group ("": none)
  std::uint64_t state_since_cycle = 0;   // the cycle at which it entered its state
  std::uint64_t active_since_cycle = 0;  // the cycle of its last activation (a switch's effective cycle)
  std::string error;  // the last error message, if any
  std::vector<std::pair<std::string, double>> counters;  // Component::counters(), once stopped
};

class Runtime {
 public:
  // Prepares to run `process` of a validated deployment, with component types from `registry`
  // (validateDeployment has loaded the deployment's plugins into it). Throws RuntimeError for an
  // unknown process.
  Runtime(const Deployment& deployment, const std::string& process, ComponentRegistry& registry,
          RuntimeOptions options = {});
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Instantiates the components, sets their parameters, configures them, creates and matches
  // every DDS entity, activates the components declared active and starts their threads. On
  // failure undoes all of it and throws RuntimeError naming the component (and port).
  void start();
  // Stops the threads, deactivates and cleans up every component, deletes every DDS entity.
  // Idempotent; called by the destructor.
  void stop();

  enum class WaitResult {
    kFinished,     // a component of this process has finished (or the duration is over)
    kError,        // a component of this process is in error
    kTimeout,      // timeout_s passed
    kPeerStopped,  // another process of the deployment has stopped (cleanly)
    kPeerFailed,   // another process of the deployment has failed or died
  };
  // Blocks until a component has finished (its update() returned kFinished: the plant at the end
  // of its run, a trajectory at its goal; or the deployment's duration is over), or one is in
  // error, or another process of the deployment stops, fails or dies, or timeout_s passes (< 0:
  // no timeout). The other components keep running until stop(). waitReason() says what happened.
  WaitResult wait(double timeout_s);
  const std::string& waitReason() const;
  // Lets the components finish the cycles in flight: returns once no component has run a cycle or
  // received a sample for quiet_s, and every reliable reader outside the process (a recorder, an
  // observer elsewhere) has acknowledged every sample this process's writers wrote (or after
  // max_s in all). Call before stop() at the end of a run, so that, for instance, a metrics
  // component sees the last cycle whose inputs were already sent, and a recorder has the run's
  // last samples (a writer deleted before its readers acknowledged takes them with it).
  void settle(double quiet_s, double max_s);

  // Lifecycle transitions at a cycle boundary: the component's thread applies it before running
  // the first cycle >= at_cycle (0: the next cycle). Thread-safe; false if the component is
  // unknown, not in a state that allows it, a transition is already pending, or it is a member of
  // a switch group (members change hands only through requestSwitch: two separate calls could
  // leave a cycle to neither member or give it to both).
  bool requestActivate(const std::string& component, std::uint64_t at_cycle = 0);
  bool requestDeactivate(const std::string& component, std::uint64_t at_cycle = 0);

  // Switches members of switch groups at a cycle boundary (see the header comment). Blocks until
  // the group's threads have applied it, it is refused, or spec.timeout passes. Thread-safe (one
  // switch at a time); not for a real-time thread. Refusals (nothing changes under STRICT): an
  // unknown component, one of another process or of no switch group, a member already active (or
  // not active, to deactivate), two members of one group, a deactivation without an activation in
  // its group (the command topic would have no writer), a previous switch of the group not yet
  // applied, an onActivate() that throws, no cycle run within the timeout. `arrival_ns`
  // (CLOCK_MONOTONIC; 0: now) is when the request arrived, for the latency.
  SwitchOutcome requestSwitch(const SwitchSpec& spec, std::int64_t arrival_ns = 0);
  // Loads a component into the running process (the service behind singularis switch --load):
  // `fragment` is one <component ...> element in the deployment file's syntax, state="inactive"
  // and group="..." required. It is validated with every check of the validator against the
  // running deployment (the deployment file with the fragment in this process's element, and
  // <plugin library="..."/> when a library is named; the messages say "fragment line N"). A
  // library is accepted only if, after realpath, it is one of the deployment's <plugin> files or
  // lies directly in one of its <plugin_dir>s; anything else is refused unopened (and the registry
  // loads no file without the Singularis note: plugin_file.hpp),
  // its name must be new, then the component is instantiated, configured (an onConfigure that
  // throws refuses it), its writers and readers are created with the bindings' profiles and
  // matched within match_timeout_s (<= 0: 5 s), and it joins its switch group inactive, on a
  // thread of its own or, for a data-triggered component of a process with the shared executor,
  // on that executor (which adopts it between two passes). requestSwitch can then activate it.
  // Refused with a reason, nothing changed, on any failure. Thread-safe (one load or switch at a
  // time); not for a real-time thread.
  LoadOutcome loadComponent(const std::string& fragment, const std::string& library = "",
                            double match_timeout_s = 0.0);
  // Every switch made so far, in order, and the process's switch groups.
  std::vector<SwitchRecord> switchLog() const;
  std::vector<SwitchGroupReport> switchGroups() const;

  LifecycleState state(const std::string& component) const;
  // The component instance (for tests and tools; do not call into it while it runs).
  Component* find(const std::string& component) const;
  std::vector<ComponentReport> report() const;
  // The switch and load requests refused so far (RefusedRequest; one entry per sender and request,
  // at most 32, the rest counted in the last), and their total. Thread-safe.
  std::vector<RefusedRequest> refusedRequests() const;
  std::uint64_t refusedRequestCount() const;
  const std::string& process() const;
  int domain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The report as an aligned text table (one row per component), followed by one line per switch
// group: its active member, since which cycle, and how many switches were made.
std::string formatReport(const std::vector<ComponentReport>& report);

// The requests a process refused, one line each, for a warning: "refused 3 switch or load requests
// from outside the deployment: 2 x participant 'x' (guid …): load request of … (not an operator
// …); …" ("" if none).
std::string formatRefusedRequests(const std::string& process, const std::vector<RefusedRequest>& refused);

// The CLOCK_MONOTONIC time, ns (the clock of RuntimeOptions::epoch_ns and requestSwitch).
std::int64_t monotonicNowNs() noexcept;

// Names of the switch service's topics (types SwitchRequest and SwitchReply of ControllerSwitch.idl).
inline constexpr const char* kSwitchRequestTopic = "singularis/switch/request";
inline constexpr const char* kSwitchReplyTopic = "singularis/switch/reply";
// The load service's topics (types LoadRequest and LoadReply of ControllerSwitch.idl).
inline constexpr const char* kLoadRequestTopic = "singularis/switch/load";
inline constexpr const char* kLoadReplyTopic = "singularis/switch/load_reply";

}  // namespace singularis::framework
