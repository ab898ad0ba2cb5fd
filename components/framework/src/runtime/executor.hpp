// The threads that run the components, and the cycle accounting.
//
//  * periodic trigger: a thread of its own sleeps to absolute deadlines (epoch + k * period); before
//    each update it takes every sample its readers hold, until none remain, into the ports' rings
//    and selects the newest; overruns skip (and count) the periods they made impossible;
//  * data trigger: a thread of its own waits on the component's WaitSet; it takes every sample
//    until none remain and runs update() for the oldest cycle k for which every trigger input holds
//    a sample stamped k, in order (a cycle that can no longer complete is counted as missed);
//  * the shared executor (executor="shared"): one thread runs every data-triggered component of
//    the process, in declaration order, pass after pass while any of them made progress, then
//    waits on all of their readers at once.
// Each cycle applies, in order: the switch group's decision (SwitchCoordinator::decide), a pending
// activate/deactivate, the deployment's duration, then update() and its statistics.
//
// Threads: start() and stop() run on the thread calling Runtime::start() / stop(); adopt() on the
// loader's. The component threads own their instances' cycle state (instance.hpp); the shared
// executor's thread alone touches `shared_` and the writers' local lists once it runs (a loaded
// component is handed over through the atomic `adopt_`). No lock on any cycle path.
#pragma once

#include "instance.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>

#include <atomic>
#include <cstdint>
#include <future>
#include <string>
#include <thread>
#include <vector>

namespace singularis::framework::rt {

class Executor {
 public:
  Executor(ProcessContext& ctx, InstanceList& instances) : ctx_(ctx), instances_(instances) {}

  // CLOCK_MONOTONIC time of cycle 0 of periodic triggers; set before start().
  void setEpoch(std::int64_t epoch_ns) { epoch_ns_ = epoch_ns; }
  std::int64_t epoch() const { return epoch_ns_; }

  // Starts every component's thread (or the shared executor), then sets ctx.running. Scheduling
  // that cannot be applied is a warning, or a RuntimeError with strict_scheduling.
  void start();
  // Stops and joins every thread, then clears ctx.running.
  void stop();

  // Whether the shared executor's thread runs (a loaded data-triggered component can join it).
  bool sharedRunning() const { return shared_running_.load(); }
  // Hands a loaded data-triggered component to the shared executor and waits until its thread has
  // adopted it (or the runtime stops).
  void adopt(Instance* in);
  // Starts a loaded component's own thread; the scheduling problems ("" if none).
  std::string startLoaded(Instance* in);

 private:
  struct Pass {
    bool ran = false, left = false;
  };
  bool drain(Instance& in) noexcept;
  void applyPending(Instance& in, std::uint64_t cycle);
  std::int64_t runCycle(Instance& in, std::uint64_t cycle, double time, std::int64_t start_ns, std::int64_t jitter_ns);
  Pass pass(Instance& in) noexcept;
  bool resync(Instance& in) noexcept;
  void runData(Instance& in);
  void runPeriodic(Instance& in);
  void adoptLoaded();
  void runShared();
  std::future<std::string> startThread(Instance* in);
  static std::string applyScheduling(const Instance& in);

  ProcessContext& ctx_;
  InstanceList& instances_;
  std::int64_t epoch_ns_ = 0;
  // The shared executor.
  std::thread shared_thread_;
  std::vector<Instance*> shared_;
  fdds::WaitSet shared_waitset_;
  fdds::GuardCondition shared_wake_;
  bool shared_attached_ = false;
  std::atomic<bool> shared_running_{false};
  // A loaded data-triggered component handed to the shared executor: its thread adopts it between
  // two passes (appends it to `shared_`, adds its local deliveries to the writers' lists, which only
  // that thread reads, and waits on its readers too), then clears this.
  std::atomic<Instance*> adopt_{nullptr};
};

}  // namespace singularis::framework::rt
