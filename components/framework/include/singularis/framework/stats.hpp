// Execution statistics of a component, recorded in its thread without allocating or locking and
// read by other threads (status publication, end-of-run report).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace singularis::framework {

// A histogram of non-negative durations in ns with logarithmic buckets: exact below 32 ns, then 32
// buckets per power of two (relative error of a quantile below 1/32 ≈ 3 %), up to 2^40 ns (18 min;
// longer values land in the last bucket). One writer thread; readers see relaxed snapshots.
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 5;
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kMaxExponent = 40;
  static constexpr int kBuckets = kSub + (kMaxExponent - kSubBits + 1) * kSub;

  void record(std::int64_t ns) noexcept;
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_relaxed); }
  std::int64_t max() const noexcept { return max_.load(std::memory_order_relaxed); }
  // The q-quantile (0 <= q <= 1), ns: the midpoint of the bucket holding the ceil(q n)-th value
  // (the exact maximum for q = 1); 0 when empty.
  double quantile(double q) const noexcept;
  void reset() noexcept;

  static int bucketOf(std::uint64_t ns) noexcept;
  static std::uint64_t bucketLow(int bucket) noexcept;
  static std::uint64_t bucketWidth(int bucket) noexcept;

 private:
  std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_{0};
};

// Everything the framework measures about one component.
struct ComponentStats {
  LatencyHistogram exec_time;            // duration of update(), ns
  LatencyHistogram jitter;               // start jitter, ns (see ComponentStatus.idl)
  std::atomic<std::uint64_t> cycles{0};  // updates run
  std::atomic<std::uint64_t> deadline_misses{0};
  std::atomic<std::uint64_t> missed_cycles{0};
  std::atomic<std::uint64_t> update_errors{0};
  std::atomic<std::uint64_t> last_cycle{0};
  std::atomic<double> last_time{0.0};
  std::atomic<std::uint64_t> state_since_cycle{0};
  std::atomic<std::uint64_t> activations{0};
  std::atomic<std::uint64_t> active_since_cycle{0};  // the cycle of the last activation

  // Single-writer increment (the component's thread).
  static void bump(std::atomic<std::uint64_t>& c, std::uint64_t n = 1) noexcept {
    c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }
};

}  // namespace singularis::framework
