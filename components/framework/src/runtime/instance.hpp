// One component of the process and everything the runtime keeps for it: the component object, its
// DataWriters and DataReaders (created by dds_entities), its input ports, its WaitSet, statistics,
// lifecycle state, pending transition and switch-group membership; and the list of them.
//
// Threads: the component's own thread (or the shared executor's) runs its cycles and is the only
// one to touch its rings, `has_last`, `last_cycle`, `group_should`, `take_over`; the atomics are
// read by any thread (report, status, switches). Everything else is written before its thread
// starts (start(), or the loader before it hands the instance over) and read-only afterwards,
// except `error`, under `error_mutex`.
#pragma once

#include "../access.hpp"
#include "context.hpp"
#include "singularis/framework/stats.hpp"
#include "trust.hpp"

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>

#include <array>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace eprosima::fastdds::dds {
class DataReader;
class DataWriter;
}  // namespace eprosima::fastdds::dds

namespace singularis::framework::rt {

namespace fdds = eprosima::fastdds::dds;

// An append-only list of fixed capacity: one thread appends (the new size is published after the
// element), any thread iterates what has been published, and nothing is ever moved or reallocated,
// so a member thread may iterate it while the service thread appends a loaded component.
template <class T, std::size_t N>
class FixedList {
 public:
  bool push_back(T v) {
    const std::size_t n = size_.load(std::memory_order_relaxed);
    if (n >= N) return false;
    items_[n] = std::move(v);
    size_.store(n + 1, std::memory_order_seq_cst);
    return true;
  }
  std::size_t size() const noexcept { return size_.load(std::memory_order_seq_cst); }
  T* begin() noexcept { return items_.data(); }
  T* end() noexcept { return items_.data() + size(); }
  const T* begin() const noexcept { return items_.data(); }
  const T* end() const noexcept { return items_.data() + size(); }
  T& operator[](std::size_t i) noexcept { return items_[i]; }
  const T& operator[](std::size_t i) const noexcept { return items_[i]; }

 private:
  std::array<T, N> items_{};
  std::atomic<std::size_t> size_{0};
};

// Components a process can hold, declared and loaded.
constexpr std::size_t kMaxInstances = 256;

enum Pending : int { kNone = 0, kActivate = 1, kDeactivate = 2 };

// An output's DataWriter, and the inputs of the same executor thread it feeds directly.
class DdsWriter final : public detail::WriterHandle {
 public:
  bool write(void* sample) noexcept override;
  // Why the last failed write failed ("" after a successful one): the error message of a
  // component whose update() then returns an error names it. Written and read by the thread that
  // runs the component; fixed size, so recording a failure never allocates.
  const char* lastFailure() const noexcept { return failure_; }
  // Waits at most `seconds` until every reliable reader has acknowledged every sample written
  // (at once for a best-effort writer). The end of a run, never a cycle.
  void waitForAcknowledgments(double seconds) noexcept;
  std::vector<InputBase*> local;  // input ports fed directly by this writer (DdsEntities::connect)
  // Lockstep flow control (write()): every ack_every samples, wait for the readers'
  // acknowledgements: kAckSlice, or kAckBound at the kUnackedWaits-th wait in a row without them.
  int ack_every = 0, since_ack = 0, unacked_waits = 0;
  static constexpr int kUnackedWaits = 3;
  static inline const eprosima::fastrtps::Duration_t kAckSlice{0, 500000000u}, kAckBound{30, 0};
  OutputBase* port = nullptr;
  const PortBinding* binding = nullptr;
  fdds::DataWriter* writer = nullptr;
  int expected_readers = 0;
  // Whom it waits for ("the reader of process 'p' component 'c' port 'x'; 1 external reader ...")
  // and how many incompatible-QoS events of it the log has named: the thread that waits for
  // matching and Runtime::wait (DdsEntities::noticeIncompatible), never a component thread.
  std::string waits_for;
  std::uint32_t incompatible_logged = 0;
  // How many matched readers the log has reported beyond `expected_readers`
  // (DdsEntities::noticeUndeclaredReaders; the same threads).
  int undeclared_logged = 0;

 private:
  void fail(const char* what, const char* detail) noexcept;
  char failure_[160] = {};
};

struct DdsReader {
  InputBase* port = nullptr;
  const PortBinding* binding = nullptr;
  fdds::DataReader* reader = nullptr;
  int expected_writers = 0;
  std::string waits_for;  // as DdsWriter's
  std::uint32_t incompatible_logged = 0;
  // The deployment's participants, when the deployment writes the topic: only their samples are
  // accepted (trust.hpp). Null: an external input, which accepts any writer.
  const TrustedWriters* trusted = nullptr;
  // Its content filter (trust_filter.hpp), when trusted: refuses foreign samples on reception.
  const class TrustFilter* filter = nullptr;
  // The GUID of the first writer refused: written by the component's thread before the refusal
  // count (InputBase::foreignSamples) first becomes non-zero, read by others only after that.
  std::array<std::uint8_t, 16> first_foreign{};
  // How many refusals have been reported in the log (the thread calling Runtime::wait / stop).
  std::uint64_t foreign_logged = 0;
};

struct SwitchGroup;

struct Instance {
  const ComponentSpec* spec = nullptr;
  std::unique_ptr<Component> comp;
  std::atomic<LifecycleState> state{LifecycleState::kUnconfigured};
  // The state when the runtime stopped it (the report shows it rather than the state after cleanup).
  std::optional<LifecycleState> end_state;
  ComponentStats stats;
  std::vector<DdsReader> readers;
  std::vector<std::unique_ptr<DdsWriter>> writers;
  std::vector<InputBase*> inputs;          // every input port
  std::vector<InputBase*> trigger_inputs;  // data trigger
  // Realtime data trigger with no lossless trigger input: a pass runs the newest complete cycle
  // only (see Executor::pass()).
  bool latest_only = false;
  // A loaded component on the shared executor: the local deliveries its inputs need, added to the
  // writers' lists by the executor thread when it adopts it.
  std::vector<std::pair<DdsWriter*, InputBase*>> adopt_feeds;
  std::thread thread;
  std::atomic<bool> stop{false};
  fdds::GuardCondition wake;
  fdds::WaitSet waitset;
  bool attached = false;
  std::atomic<int> pending{kNone};
  std::atomic<std::uint64_t> pending_cycle{0};
  // Switch group membership (see switch_groups.hpp).
  SwitchGroup* group = nullptr;
  int group_index = -1;
  std::atomic<std::uint64_t> started{0};  // 1 + the last cycle this member started (0: none)
  bool group_should = false;              // its thread: active at the previous cycle, by the group word
  bool take_over = false;                 // its thread: call onTakeOver before the next update
  std::atomic<std::int64_t> took_over_ns{0};  // when it last took over (CLOCK_MONOTONIC)
  bool has_last = false;
  bool has_run = false;  // a cycle has run (has_last may be set by a resync before the first one)
  std::uint64_t last_cycle = 0;
  std::int64_t period_ns = 0;
  std::int64_t deadline_ns = 0;
  mutable std::mutex error_mutex;
  std::string error;  // written on the error path only

  void setError(const std::string& e);
  std::string lastError() const;
};

// Declared components, then loaded ones (appended by the loader while the others run).
class InstanceList {
 public:
  bool push_back(std::unique_ptr<Instance> in) { return list_.push_back(std::move(in)); }
  std::size_t size() const noexcept { return list_.size(); }
  auto begin() noexcept { return list_.begin(); }
  auto end() noexcept { return list_.end(); }
  auto begin() const noexcept { return list_.begin(); }
  auto end() const noexcept { return list_.end(); }
  Instance* find(const std::string& name) const;

 private:
  FixedList<std::unique_ptr<Instance>, kMaxInstances> list_;
};

// "process 'p' component 'c'" (+ " port 'x'").
std::string who(const ProcessContext& ctx, const Instance& in, const std::string& port = "");

// ---- lifecycle (never concurrent with update(): the instance's thread, or before it runs) ----

// Runs a hook; a throw moves the component to Error with the message, and returns false.
template <class F>
bool hook(Instance& in, const char* what, F&& f);
void enterError(Instance& in, const std::string& message);
bool activate(Instance& in, std::uint64_t cycle);
bool deactivate(Instance& in, std::uint64_t cycle);

// An instance of `spec` with its parameters set and its ports bound (not configured, no DDS
// endpoint). Throws RuntimeError naming the component (and port or parameter).
std::unique_ptr<Instance> makeInstance(const ProcessContext& ctx, const ComponentSpec& spec);

// What the instance did (statistics, state, counters once the threads have stopped).
ComponentReport reportOf(const ProcessContext& ctx, const Instance& in);

template <class F>
bool hook(Instance& in, const char* what, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    enterError(in, std::string(what) + " failed: " + e.what());
  } catch (...) {
    enterError(in, std::string(what) + " failed with an unknown exception");
  }
  return false;
}

}  // namespace singularis::framework::rt
