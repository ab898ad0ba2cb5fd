// Framework-internal access to the parts of components and ports that only the runtime (or a test
// harness) may touch: binding, the receive rings, the running cycle.
#pragma once

#include "singularis/framework/component.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

namespace singularis::framework::detail {

struct ComponentAccess {
  static ComponentContext& context(Component& c) { return c.context_; }
  static void setCycle(Component& c, const CycleInfo& info) noexcept { c.cycle_ = info; }
  // A port of a type known only at run time (a component described by a plugin's manifest).
  static void addPort(Component& c, PortBase& port, std::string name, std::string description, PortDirection direction,
                      const TopicType& type, const PortOptions& options) {
    c.addPort(port, std::move(name), std::move(description), direction, type, options);
  }
};

struct PortAccess {
  static void bind(PortBase& p, const std::string& topic) { p.topic_ = topic; }
  static void setWriter(OutputBase& o, WriterHandle* w) noexcept { o.writer_ = w; }

  static void allocate(InputBase& in) {
    const int depth = in.options().depth > 0 ? in.options().depth : kDefaultInputDepth;
    in.allocate(static_cast<std::size_t>(depth));
    in.selected_ = -1;
    in.arrivals_.store(0, std::memory_order_relaxed);
    in.overwritten_.store(0, std::memory_order_relaxed);
    in.foreign_.store(0, std::memory_order_relaxed);
    in.foreign_filtered_.store(0, std::memory_order_relaxed);
    in.foreign_final_.store(false, std::memory_order_relaxed);
    in.seen_ = 0;
  }

  // Outside the ring: where a filtered input takes a sample before it knows whether to accept it.
  static void* spareSlot(InputBase& in) noexcept { return in.slotData(in.slots_.size()); }
  // A sample taken into spareSlot() is accepted: it becomes the one at nextSlot() (commit next).
  static void acceptSpare(InputBase& in) noexcept { in.type().copy(nextSlot(in), spareSlot(in)); }
  // A sample was refused (a writer outside the deployment); returns the new count.
  static std::uint64_t refuse(InputBase& in) noexcept {
    const std::uint64_t n = in.foreign_.load(std::memory_order_relaxed) + 1;
    in.foreign_.store(n, std::memory_order_release);
    return n;
  }

  // A sample kept out of the reader's history by its content filter (a DDS thread; any number of
  // them at once). Returns the new count of such samples.
  static std::uint64_t refuseFiltered(InputBase& in) noexcept {
    if (in.foreign_final_.load(std::memory_order_acquire)) return in.foreign_filtered_.load(std::memory_order_relaxed);
    return in.foreign_filtered_.fetch_add(1, std::memory_order_relaxed) + 1;
  }
  // The run's counts are final (the last status is about to be published).
  static void finalForeign(InputBase& in) noexcept { in.foreign_final_.store(true, std::memory_order_release); }

  // Where the next sample goes (the oldest slot).
  static void* nextSlot(InputBase& in) noexcept {
    return in.slotData(in.slotOf(in.arrivals_.load(std::memory_order_relaxed) + 1));
  }
  // Whether nextSlot() holds a sample of a cycle after `last` (or any, before the first cycle)
  // that has not been run yet: overwriting it would lose it.
  static bool nextSlotPending(const InputBase& in, bool has_last, std::uint64_t last) noexcept {
    const InputBase::Slot& s = in.slots_[in.slotOf(in.arrivals_.load(std::memory_order_relaxed) + 1)];
    return s.arrival != 0 && (!has_last || s.cycle > last);
  }
  // The sample written at nextSlot() is complete.
  static void commit(InputBase& in, std::int64_t source_ns) noexcept {
    const std::uint64_t a = in.arrivals_.load(std::memory_order_relaxed) + 1;
    const std::size_t i = in.slotOf(a);
    InputBase::Slot& s = in.slots_[i];
    if (s.arrival != 0 && s.arrival > in.seen_)
      in.overwritten_.store(in.overwritten_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (in.selected_ == static_cast<int>(i)) in.selected_ = -1;
    const void* data = in.slotData(i);
    s.arrival = a;
    s.cycle = in.type().cycle_of(data);
    s.time = in.type().time_of(data);
    s.source_ns = source_ns;
    in.arrivals_.store(a, std::memory_order_relaxed);
  }

  // The slot at nextSlot() was written with something that is not a sample: mark it empty.
  static void discardNext(InputBase& in) noexcept {
    const std::size_t i = in.slotOf(in.arrivals_.load(std::memory_order_relaxed) + 1);
    if (in.selected_ == static_cast<int>(i)) in.selected_ = -1;
    in.slots_[i] = InputBase::Slot();
  }

  static bool selectNewest(InputBase& in) noexcept {
    const std::uint64_t a = in.arrivals_.load(std::memory_order_relaxed);
    const std::size_t i = a == 0 ? 0 : in.slotOf(a);
    if (a == 0 || in.slots_[i].arrival != a) {
      in.selected_ = -1;
      return false;
    }
    in.selected_ = static_cast<int>(i);
    return true;
  }
  // The newest sample stamped with `cycle`.
  static bool selectCycle(InputBase& in, std::uint64_t cycle) noexcept {
    int best = -1;
    std::uint64_t best_arrival = 0;
    for (std::size_t i = 0; i < in.slots_.size(); ++i) {
      const InputBase::Slot& s = in.slots_[i];
      if (s.arrival != 0 && s.cycle == cycle && s.arrival > best_arrival) {
        best = static_cast<int>(i);
        best_arrival = s.arrival;
      }
    }
    in.selected_ = best;
    return best >= 0;
  }
  static bool hasCycle(const InputBase& in, std::uint64_t cycle) noexcept {
    for (const InputBase::Slot& s : in.slots_)
      if (s.arrival != 0 && s.cycle == cycle) return true;
    return false;
  }
  // The cycle of the sample that arrived last (0 when none).
  static std::uint64_t newestCycle(const InputBase& in) noexcept {
    const std::uint64_t a = in.arrivals_.load(std::memory_order_relaxed);
    if (a == 0) return 0;
    const InputBase::Slot& s = in.slots_[in.slotOf(a)];
    return s.arrival == a ? s.cycle : 0;
  }
  // The smallest (or, with `largest`, the largest) cycle held that is above `after` (any, if
  // !has_after) and that every port in [first, last) also holds.
  template <class It>
  static std::optional<std::uint64_t> completeCycle(It first, It last, bool has_after, std::uint64_t after,
                                                    bool largest = false) noexcept {
    if (first == last) return std::nullopt;
    std::optional<std::uint64_t> best;
    for (const InputBase::Slot& s : (*first)->slots_) {
      if (s.arrival == 0 || (has_after && s.cycle <= after)) continue;
      if (best && (largest ? s.cycle <= *best : s.cycle >= *best)) continue;
      bool all = true;
      for (It it = std::next(first); it != last && all; ++it) all = hasCycle(**it, s.cycle);
      if (all) best = s.cycle;
    }
    return best;
  }
  static std::int64_t selectedSourceNs(const InputBase& in) noexcept {
    return in.selected_ >= 0 ? in.slots_[static_cast<std::size_t>(in.selected_)].source_ns : 0;
  }
  // After an update: what it saw is no longer new.
  static void consumed(InputBase& in) noexcept {
    if (in.selected_ >= 0) in.seen_ = std::max(in.seen_, in.slots_[static_cast<std::size_t>(in.selected_)].arrival);
  }
  static void consumedAll(InputBase& in) noexcept { in.seen_ = in.arrivals_.load(std::memory_order_relaxed); }
};

}  // namespace singularis::framework::detail
