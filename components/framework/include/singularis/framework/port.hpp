// Component ports: typed inputs and outputs that the framework connects to DDS topics.
//
// A component declares its ports as members and registers them in its constructor
// (Component::declareInput / declareOutput) with a name, the topic type (the template argument:
// a class generated from idl/) and a description. The deployment binds each port to a topic with a
// QoS profile; the runtime creates the DataReader or DataWriter. The component never sees them:
//
//  * Input<T>: the runtime takes every sample that arrived into a small preallocated ring before
//    each update, then selects one: for a data-triggered component the sample of the cycle being
//    run, otherwise the newest. get() returns it (a zero sample before any arrived).
//  * Output<T>: the component fills sample() and calls write(), which stamps the sample with the
//    cycle and time of the running update and hands it to DDS; the result is returned and counted.
//
// Everything here is real-time safe after the runtime has bound the ports: no allocation, no lock,
// no exception.
#pragma once

#include "singularis/framework/topic_type.hpp"

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace singularis::framework {

class Component;

enum class PortDirection { kInput, kOutput };
const char* toString(PortDirection direction);  // "input", "output"

struct PortOptions {
  // Input only: the component works without it, so the deployment may leave it unbound.
  bool optional = false;
  // Output only: a command path (the torque command). Its topic may have a single writer, or a
  // switchable set of writers (one group, at most one initially active); the validator checks it.
  bool command = false;
  // Input only: slots of the receive ring (0: kDefaultInputDepth). Enough for the samples that
  // can arrive between two updates; older ones are overwritten (and counted).
  int depth = 0;
  // Input of a data trigger only: never overwrite a sample of a cycle not yet run; leave it in the
  // DDS reader until the ring has room. With a KEEP_ALL reader (profile lockstep_observer) and a
  // KEEP_ALL writer, the writer then waits for this component: nothing is lost, the graph slows.
  bool lossless = false;

  static PortOptions optionalInput() {
    PortOptions o;
    o.optional = true;
    return o;
  }
  static PortOptions losslessInput(int depth) {
    PortOptions o;
    o.lossless = true;
    o.depth = depth;
    return o;
  }
  static PortOptions commandOutput() {
    PortOptions o;
    o.command = true;
    return o;
  }
};

inline constexpr int kDefaultInputDepth = 4;

// The cycle an update runs for.
struct CycleInfo {
  // Cycle index k (see idl/Common.idl): for a data trigger the cycle of its input samples, for a
  // periodic trigger the number of periods since the deployment's epoch.
  std::uint64_t cycle = 0;
  // Time of cycle k, s: the inputs' stamp time (data trigger) or k * period (periodic).
  double time = 0.0;
  // CLOCK_MONOTONIC at the start of the update, ns.
  std::int64_t start_ns = 0;
};

namespace detail {
// Where an output's samples go: a DDS DataWriter in the runtime, a capture in a test harness.
class WriterHandle {
 public:
  virtual ~WriterHandle() = default;
  virtual bool write(void* sample) noexcept = 0;
};
struct PortAccess;
}  // namespace detail

class PortBase {
 public:
  virtual ~PortBase() = default;
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;

  const std::string& name() const noexcept { return name_; }
  const std::string& description() const noexcept { return description_; }
  PortDirection direction() const noexcept { return direction_; }
  const TopicType& type() const noexcept { return *type_; }
  const PortOptions& options() const noexcept { return options_; }
  // The topic the deployment bound it to (empty: unbound).
  const std::string& topic() const noexcept { return topic_; }
  bool bound() const noexcept { return !topic_.empty(); }

 protected:
  PortBase() = default;

 private:
  friend class Component;
  friend struct detail::PortAccess;
  std::string name_, description_, topic_;
  PortDirection direction_ = PortDirection::kInput;
  const TopicType* type_ = nullptr;
  PortOptions options_;

 protected:
  const CycleInfo* clock_ = nullptr;  // the owner's running cycle
};

class InputBase : public PortBase {
 public:
  // A sample is selected for this update (false until the first one arrives).
  bool valid() const noexcept { return selected_ >= 0; }
  // The selected sample arrived since the previous update.
  bool fresh() const noexcept { return selected_ >= 0 && slots_[static_cast<std::size_t>(selected_)].arrival > seen_; }
  // Cycle and time stamped on the selected sample (0 when none).
  std::uint64_t cycle() const noexcept {
    return selected_ >= 0 ? slots_[static_cast<std::size_t>(selected_)].cycle : 0;
  }
  double time() const noexcept { return selected_ >= 0 ? slots_[static_cast<std::size_t>(selected_)].time : 0.0; }
  // Samples received so far, and samples overwritten in the ring before any update saw them.
  std::uint64_t received() const noexcept { return arrivals_.load(std::memory_order_relaxed); }
  std::uint64_t overwritten() const noexcept { return overwritten_.load(std::memory_order_relaxed); }
  // Samples refused: written by a DDS participant outside the deployment on a topic that the
  // deployment writes itself (components/framework/README.md, "Who may write"). They never reach
  // the ring (most are kept out of the reader's history by its content filter, the rest are
  // refused when taken: trust.hpp).
  std::uint64_t foreignSamples() const noexcept {
    return foreign_.load(std::memory_order_relaxed) + foreign_filtered_.load(std::memory_order_relaxed);
  }

 protected:
  struct Slot {
    std::uint64_t cycle = 0;
    double time = 0.0;
    std::uint64_t arrival = 0;   // 1-based arrival number; 0: empty
    std::int64_t source_ns = 0;  // the writer's source timestamp (CLOCK_REALTIME), ns
  };
  virtual void* slotData(std::size_t slot) noexcept = 0;
  virtual void allocate(std::size_t depth) = 0;
  std::size_t slotOf(std::uint64_t arrival) const noexcept {
    return static_cast<std::size_t>((arrival - 1) % slots_.size());
  }

  std::vector<Slot> slots_;
  int selected_ = -1;
  std::atomic<std::uint64_t> arrivals_{0};  // written by the owner's thread only
  std::atomic<std::uint64_t> overwritten_{0};
  std::atomic<std::uint64_t> foreign_{0};  // written by the owner's thread only
  std::atomic<std::uint64_t> foreign_filtered_{0};  // by DDS's threads (the reader's content filter)
  // Set when the run's counts are final (Runtime::stop, before the last status): a sample the
  // filter refuses afterwards is still refused, not counted, so that the report equals the status.
  std::atomic<bool> foreign_final_{false};
  std::uint64_t seen_ = 0;  // arrivals_ when the previous update ended

 private:
  friend struct detail::PortAccess;
};

template <class T>
class Input final : public InputBase {
 public:
  Input() = default;
  // The selected sample (a value-initialised one when none is selected).
  const T& get() const noexcept { return selected_ >= 0 ? ring_[static_cast<std::size_t>(selected_)] : empty_; }
  const T& operator*() const noexcept { return get(); }
  const T* operator->() const noexcept { return &get(); }
  // Calls f(const T&) for every sample received since the previous update, oldest first (for
  // sporadic inputs: goals, requests). Samples overwritten in the ring are not seen.
  template <class F>
  void forEachNew(F&& f) const {
    const std::uint64_t n = arrivals_.load(std::memory_order_relaxed);
    for (std::uint64_t a = seen_ + 1; a <= n; ++a) {
      const std::size_t i = slotOf(a);
      if (slots_[i].arrival == a) f(ring_[i]);
    }
  }

 private:
  // slotData(depth) is the spare sample: where a filtered DDS input takes a sample before it knows
  // whether to accept it (a refused one must not overwrite a slot of the ring).
  void* slotData(std::size_t slot) noexcept override { return &ring_[slot]; }
  void allocate(std::size_t depth) override {
    ring_.assign(depth + 1, T());
    slots_.assign(depth, Slot());
  }
  std::vector<T> ring_;
  T empty_{};
};

class OutputBase : public PortBase {
 public:
  // write() calls that DDS accepted, and that it refused.
  std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_relaxed); }
  std::uint64_t failures() const noexcept { return failures_.load(std::memory_order_relaxed); }

 protected:
  // Hands the sample to the writer; counts the outcome. An unbound output accepts and drops it.
  bool publish(void* sample) noexcept;

 private:
  friend struct detail::PortAccess;
  detail::WriterHandle* writer_ = nullptr;
  std::atomic<std::uint64_t> writes_{0};
  std::atomic<std::uint64_t> failures_{0};
};

template <class T>
class Output final : public OutputBase {
 public:
  Output() = default;
  // The sample to fill (preallocated; keeps its contents between writes).
  T& sample() noexcept { return sample_; }
  T& operator*() noexcept { return sample_; }
  T* operator->() noexcept { return &sample_; }
  // Stamps the sample with the running update's cycle and time and writes it. False if DDS refused
  // it (counted in failures()); the update decides what that means.
  bool write() noexcept {
    if (clock_ != nullptr) type().set_stamp(&sample_, clock_->cycle, clock_->time);
    return publish(&sample_);
  }
  // Writes the sample stamped with another cycle (a plant publishing the state of cycle k + 1).
  bool write(std::uint64_t cycle, double time) noexcept {
    type().set_stamp(&sample_, cycle, time);
    return publish(&sample_);
  }

 private:
  T sample_{};
};

}  // namespace singularis::framework
