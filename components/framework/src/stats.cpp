#include "singularis/framework/stats.hpp"

#include <cmath>

namespace singularis::framework {

int LatencyHistogram::bucketOf(std::uint64_t ns) noexcept {
  if (ns < static_cast<std::uint64_t>(kSub)) return static_cast<int>(ns);
  const int e = 63 - __builtin_clzll(ns);  // ns in [2^e, 2^(e+1)), e >= kSubBits
  if (e > kMaxExponent) return kBuckets - 1;
  const int shift = e - kSubBits;
  const int sub = static_cast<int>((ns >> shift) - static_cast<std::uint64_t>(kSub));
  return kSub + (e - kSubBits) * kSub + sub;
}

std::uint64_t LatencyHistogram::bucketLow(int bucket) noexcept {
  if (bucket < kSub) return static_cast<std::uint64_t>(bucket);
  const int octave = (bucket - kSub) / kSub;
  const int sub = (bucket - kSub) % kSub;
  return static_cast<std::uint64_t>(kSub + sub) << octave;
}

std::uint64_t LatencyHistogram::bucketWidth(int bucket) noexcept {
  if (bucket < kSub) return 1;
  return std::uint64_t{1} << ((bucket - kSub) / kSub);
}

void LatencyHistogram::record(std::int64_t ns) noexcept {
  const std::uint64_t v = ns < 0 ? 0 : static_cast<std::uint64_t>(ns);
  std::atomic<std::uint64_t>& c = counts_[static_cast<std::size_t>(bucketOf(v))];
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (static_cast<std::int64_t>(v) > max_.load(std::memory_order_relaxed))
    max_.store(static_cast<std::int64_t>(v), std::memory_order_relaxed);
}

double LatencyHistogram::quantile(double q) const noexcept {
  std::uint64_t n = 0;
  for (const auto& c : counts_) n += c.load(std::memory_order_relaxed);
  if (n == 0) return 0.0;
  if (q >= 1.0) return static_cast<double>(max());
  if (q < 0.0) q = 0.0;
  std::uint64_t rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
  if (rank == 0) rank = 1;
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[static_cast<std::size_t>(b)].load(std::memory_order_relaxed);
    if (seen >= rank) {
      const double mid = b < kSub ? static_cast<double>(b)
                                  : static_cast<double>(bucketLow(b)) + 0.5 * static_cast<double>(bucketWidth(b) - 1);
      const double mx = static_cast<double>(max());
      return mid > mx ? mx : mid;
    }
  }
  return static_cast<double>(max());
}

void LatencyHistogram::reset() noexcept {
  for (auto& c : counts_) c.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_.store(0, std::memory_order_relaxed);
}

}  // namespace singularis::framework
