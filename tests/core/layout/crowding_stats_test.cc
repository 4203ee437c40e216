#include "core/layout/crowding_stats.h"

#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace hl::layout {
namespace {

// A bucket's percentiles are the nearest-rank values of its times: what Percentile (a sort) gives,
// for any count of values, ties included.
TEST(CrowdingBucketTest, PercentilesAreTheNearestRanksOfTheSortedTimes) {
  std::mt19937 rng(5);
  for (int n : {1, 2, 3, 7, 10, 99, 100, 101, 1000, 4099}) {
    std::vector<double> ms;
    std::uniform_int_distribution<int> value(0, n / 3 + 1);  // many ties
    for (int i = 0; i < n; ++i) ms.push_back(value(rng) * 0.25);
    const CrowdingBucket b = MakeCrowdingBucket(3, 0.1, n, n, 0, ms);
    EXPECT_EQ(b.p50_ms, Percentile(ms, 0.5)) << n;
    EXPECT_EQ(b.p90_ms, Percentile(ms, 0.9)) << n;
    EXPECT_EQ(b.p99_ms, Percentile(ms, 0.99)) << n;
    EXPECT_EQ(b.max_ms, Percentile(ms, 1.0)) << n;
    EXPECT_EQ(b.rooms, n);
    EXPECT_DOUBLE_EQ(b.crowding_lo, 0.3);
  }
  const CrowdingBucket empty = MakeCrowdingBucket(0, 0.1, 0, 0, 0, {});
  EXPECT_EQ(empty.p50_ms, 0);
  EXPECT_EQ(empty.max_ms, 0);
}

TEST(CrowdingBucketTest, NearestRankOfASmallKnownSet) {
  // 10 values 1..10 (shuffled): p50 is the 5th, p90 the 9th, p99 and max the 10th.
  const CrowdingBucket b = MakeCrowdingBucket(0, 0.1, 10, 10, 0, {7, 3, 10, 1, 9, 2, 8, 4, 6, 5});
  EXPECT_EQ(b.p50_ms, 5);
  EXPECT_EQ(b.p90_ms, 9);
  EXPECT_EQ(b.p99_ms, 10);
  EXPECT_EQ(b.max_ms, 10);
}

}  // namespace
}  // namespace hl::layout
