// The latency histogram against exact order statistics of the same samples.
#include "singularis/framework/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using singularis::framework::LatencyHistogram;

TEST(Stats, BucketsCoverTheRangeWithoutGaps) {
  for (int b = 0; b + 1 < LatencyHistogram::kBuckets; ++b) {
    EXPECT_EQ(LatencyHistogram::bucketLow(b) + LatencyHistogram::bucketWidth(b), LatencyHistogram::bucketLow(b + 1))
        << b;
    EXPECT_EQ(LatencyHistogram::bucketOf(LatencyHistogram::bucketLow(b)), b);
    EXPECT_EQ(LatencyHistogram::bucketOf(LatencyHistogram::bucketLow(b + 1) - 1), b);
  }
}

TEST(Stats, QuantilesWithinThreePercentOfExact) {
  std::mt19937_64 rng(42);
  std::lognormal_distribution<double> dist(std::log(20000.0), 0.8);  // ~20 us median
  std::vector<std::int64_t> v(20000);
  auto h = std::make_unique<LatencyHistogram>();
  for (auto& x : v) {
    x = static_cast<std::int64_t>(dist(rng));
    h->record(x);
  }
  std::sort(v.begin(), v.end());
  for (double q : {0.5, 0.9, 0.99}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    const double exact = static_cast<double>(v[rank]);
    EXPECT_NEAR(h->quantile(q), exact, exact / 32.0) << q;
  }
  EXPECT_EQ(h->quantile(1.0), static_cast<double>(v.back()));
  EXPECT_EQ(h->max(), v.back());
  EXPECT_EQ(h->count(), v.size());
  h->reset();
  EXPECT_EQ(h->quantile(0.5), 0.0);
}

TEST(Stats, SmallAndNegativeValues) {
  auto h = std::make_unique<LatencyHistogram>();
  h->record(-5);
  h->record(3);
  h->record(3);
  EXPECT_EQ(h->quantile(0.5), 3.0);
  EXPECT_EQ(h->quantile(0.0), 0.0);
}

}  // namespace
