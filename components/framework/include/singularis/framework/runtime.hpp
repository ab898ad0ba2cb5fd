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
  // Fail start() when a priority or CPU affinity cannot be applied (default: warn and go on).
  bool strict_scheduling = false;
  // Seconds of deployment time (cycle time: simulated in lockstep, since the epoch in realtime)
  // after which no component runs a cycle; overrides the deployment's `duration`. 0: no limit.
  std::optional<double> duration;
  // Polled while start() waits for the other processes: true stops the start (a signal arrived).
  std::function<bool()> cancelled;
  // Where warnings are written (default std::cerr).
  std::ostream* log = nullptr;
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
  std::uint64_t last_cycle = 0;
  std::uint64_t activations = 0;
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
  // received a sample for quiet_s (or after max_s). Call before stop() at the end of a run, so
  // that, for instance, a metrics component sees the last cycle whose inputs were already sent.
  void settle(double quiet_s, double max_s);

  // Lifecycle transitions at a cycle boundary: the component's thread applies it before running
  // the first cycle >= at_cycle (0: the next cycle). Thread-safe; false if the component is
  // unknown, not in a state that allows it, or a transition is already pending.
  bool requestActivate(const std::string& component, std::uint64_t at_cycle = 0);
  bool requestDeactivate(const std::string& component, std::uint64_t at_cycle = 0);

  LifecycleState state(const std::string& component) const;
  // The component instance (for tests and tools; do not call into it while it runs).
  Component* find(const std::string& component) const;
  std::vector<ComponentReport> report() const;
  const std::string& process() const;
  int domain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The report as an aligned text table (one row per component).
std::string formatReport(const std::vector<ComponentReport>& report);

}  // namespace singularis::framework
