#include "core/priors/dpc.h"

#include <cmath>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/core/priors/priors_test_helpers.h"

namespace hl::priors {
namespace {

using geometry::kPi;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using testing::GaussianCluster;

std::vector<RelativePose> OnXAxis(const std::vector<double>& xs) {
  std::vector<RelativePose> poses;
  for (double x : xs) poses.push_back({x, 0, 0, 0});
  return poses;
}

// Thirteen samples on the x axis, all distances exact in binary:
//   A = {0, 0.125, 0.375, 0.625} (indices 0-3), B = {3, 3.25, 3.5, 3.75} (4-7),
//   C = {6, 6.25, 6.5} (8-10), two outliers 10 (11) and 14 (12).
// M = 13 * 12 / 2 = 78 pairs; ceil(0.015 * 78) = ceil(1.17) = 2, so d_c is the 2nd smallest
// distance. The smallest is 0.125 (0-1); next come seven 0.25s (1-2, 2-3, 4-5, 5-6, 6-7, 8-9,
// 9-10): d_c = 0.25 (taking the smallest instead would give 0.125).
// rho = # others within 0.25:
//   0:{1}=1  1:{0,2}=2  2:{1,3}=2  3:{2}=1  4:{5}=1  5:{4,6}=2  6:{5,7}=2  7:{6}=1
//   8:{9}=1  9:{8,10}=2  10:{9}=1  11:0  12:0
// Rank (rho desc, index asc): 1 2 5 6 9 0 3 4 7 8 10 11 12.
// delta = distance to the nearest higher-ranked sample:
//   1 (top): farthest = 14 - 0.125 = 13.875;  2: to 1 = 0.25;  5: to 2 = 3.25 - 0.375 = 2.875;
//   6: to 5 = 0.25;  9: to 6 = 6.25 - 3.5 = 2.75;  0: to 1 = 0.125;  3: to 2 = 0.25;
//   4: to 5 = 0.25;  7: to 6 = 0.25;  8: to 9 = 0.25;  10: to 9 = 0.25;
//   11: to 10 = 10 - 6.5 = 3.5;  12: to 11 = 4.
// rho_min = max(2, 0.02 * 13) = 2, delta_min = 2 d_c = 0.5: noise = {11, 12} only (5 and 9 are
// far from denser samples but dense themselves: cluster centres stay).
const std::vector<double> kHandXs = {0,    0.125, 0.375, 0.625, 3,  3.25, 3.5,
                                     3.75, 6,     6.25,  6.5,   10, 14};

// The paper's rule alone (no small-K floor).
DpcOptions PaperRule() {
  DpcOptions options;
  options.min_mean_neighbours = 0;
  return options;
}

TEST(DpcTest, PinsHandComputedRhoDeltaAndCutoff) {
  const DpcResult r = RunDpc(OnXAxis(kHandXs), PaperRule());
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.d_c, 0.25);
  EXPECT_THAT(r.rho, ElementsAre(1, 2, 2, 1, 1, 2, 2, 1, 1, 2, 1, 0, 0));
  EXPECT_THAT(r.delta, ElementsAre(0.125, 13.875, 0.25, 0.25, 0.25, 2.875, 0.25, 0.25, 0.25, 2.75,
                                   0.25, 3.5, 4.0));
  EXPECT_THAT(r.noise, ElementsAre(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1));
  EXPECT_DOUBLE_EQ(r.rho_min, 2);
  EXPECT_DOUBLE_EQ(r.delta_min, 0.5);
  EXPECT_EQ(r.kept, 11u);
  EXPECT_EQ(r.removed, 2u);
}

TEST(DpcTest, GridPathReproducesHandComputedValues) {
  DpcOptions options = PaperRule();
  options.exact_max_samples = 0;  // force the grid path
  const DpcResult r = RunDpc(OnXAxis(kHandXs), options);
  EXPECT_FALSE(r.exact);
  // 10^6 sampled ordered pairs: the smallest pair is 1/78 = 1.28 % of them, below the 1.5 %
  // quantile, so the estimate lands on 0.25 as well.
  EXPECT_DOUBLE_EQ(r.d_c, 0.25);
  EXPECT_THAT(r.rho, ElementsAre(1, 2, 2, 1, 1, 2, 2, 1, 1, 2, 1, 0, 0));
  EXPECT_THAT(r.delta, ElementsAre(0.125, 13.875, 0.25, 0.25, 0.25, 2.875, 0.25, 0.25, 0.25, 2.75,
                                   0.25, 3.5, 4.0));
  EXPECT_THAT(r.noise, ElementsAre(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1));
}

TEST(DpcTest, ThresholdOverridesAreUsed) {
  DpcOptions options = PaperRule();
  // rho_min 3: every sample is sparse enough; delta_min 3: only the top-ranked sample (13.875)
  // and the two outliers are far enough from a denser one.
  options.rho_min = 3;
  options.delta_min = 3.0;
  const DpcResult r = RunDpc(OnXAxis(kHandXs), options);
  EXPECT_DOUBLE_EQ(r.rho_min, 3);
  EXPECT_DOUBLE_EQ(r.delta_min, 3);
  EXPECT_THAT(r.noise, ElementsAre(0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1));
  options.delta_min = 2.5;  // 5 (2.875) and 9 (2.75) now qualify too
  EXPECT_THAT(RunDpc(OnXAxis(kHandXs), options).noise,
              ElementsAre(0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1));
}

// The same thirteen samples with the default small-K floor: mean rho >= 2 needs
// ceil(2 * 13 / 2) = 13 pairs within d_c. Ascending: 0.125 (1), seven 0.25s (2-8), 0.375 (0-2:
// 9), four 0.5s (1-3, 4-6, 5-7, 8-10: 10-13), so d_c = 0.5.
// rho within 0.5: 0:{1,2}=2 1:{0,2,3}=3 2:{0,1,3}=3 3:{1,2}=2 4:{5,6}=2 5:{4,6,7}=3 6:{4,5,7}=3
//   7:{5,6}=2 8:{9,10}=2 9:{8,10}=2 10:{8,9}=2 11:0 12:0.
// Rank: 1 2 5 6 0 3 4 7 8 9 10 11 12. delta: 1: 13.875; 2: 0.25; 5: 3.25 - 0.375 = 2.875;
//   6: 0.25; 0: 0.125; 3, 4, 7: 0.25; 8: to 7 = 6 - 3.75 = 2.25; 9, 10: 0.25; 11: 3.5; 12: 4.
// delta_min = 1: noise = {11, 12}.
TEST(DpcTest, SmallSetsUseTheMeanNeighbourFloor) {
  const DpcResult r = RunDpc(OnXAxis(kHandXs), DpcOptions{});
  EXPECT_DOUBLE_EQ(r.d_c, 0.5);
  EXPECT_THAT(r.rho, ElementsAre(2, 3, 3, 2, 2, 3, 3, 2, 2, 2, 2, 0, 0));
  EXPECT_THAT(r.delta, ElementsAre(0.125, 13.875, 0.25, 0.25, 0.25, 2.875, 0.25, 0.25, 2.25, 0.25,
                                   0.25, 3.5, 4.0));
  EXPECT_THAT(r.noise, ElementsAre(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1));
  EXPECT_DOUBLE_EQ(r.delta_min, 1.0);
}

TEST(DpcTest, MeanNeighbourFloorKeepsASmallTightCluster) {
  // 30 samples of one seat with 2.5 cm noise and one outlier 1 m away. The bare 1.5 % quantile
  // (position ceil(6.5) = 7 of 465) leaves most samples isolated; the floor keeps the seat.
  base::Rng rng(23);
  std::vector<RelativePose> poses = GaussianCluster(rng, {0, 0, 0.6, 3.1}, 0.025, 30);
  poses.push_back({1.0, 0, 0.6, 3.1});
  const DpcResult floor = RunDpc(poses, DpcOptions{});
  EXPECT_EQ(floor.noise.back(), 1);
  EXPECT_LE(floor.removed, 3u);
  const DpcResult bare = RunDpc(poses, PaperRule());
  EXPECT_GT(bare.removed, floor.removed);
}

TEST(DpcTest, PoseDistanceWrapsTheAngleAndWeightsIt) {
  const RelativePose a{0, 0, 0, geometry::kPi - 0.1};
  const RelativePose b{0, 0, 0, -geometry::kPi + 0.1};
  EXPECT_NEAR(PoseDistance(a, b, 1.0), 0.2, 1e-12);
  EXPECT_NEAR(PoseDistance(a, b, 2.0), 0.4, 1e-12);
  EXPECT_NEAR(PoseDistance({1, 2, 3, 0}, {4, 6, 3, 0}, 1.0), 5.0, 1e-12);
}

TEST(DpcTest, TinyInputsAreNeverNoise) {
  EXPECT_EQ(RunDpc({}, DpcOptions{}).kept, 0u);
  const DpcResult one = RunDpc(OnXAxis({1.0}), DpcOptions{});
  EXPECT_THAT(one.noise, ElementsAre(0));
  EXPECT_EQ(one.kept, 1u);
}

TEST(DpcTest, DuplicatesBeyondTheQuantileFallBackToSmallestPositiveDistance) {
  // 10 copies of one pose and 4 others: 45 of 91 pairs are 0, so the 1.5 % quantile is 0.
  std::vector<double> xs(10, 1.0);
  for (double x : {2.0, 2.5, 4.0, 8.0}) xs.push_back(x);
  const DpcResult r = RunDpc(OnXAxis(xs), DpcOptions{});
  EXPECT_DOUBLE_EQ(r.d_c, 0.5);
}

// Three 4D Gaussian clusters plus 5 % uniform outliers.
struct Labelled {
  std::vector<RelativePose> poses;
  std::vector<uint8_t> outlier;
};

Labelled ClustersWithOutliers(size_t total, uint64_t seed) {
  base::Rng rng(seed);
  Labelled out;
  const RelativePose centres[3] = {{0, 0, 0.8, 0}, {0.9, 0, -0.2, 1.6}, {-1.0, 0.4, 0, -2.5}};
  const size_t outliers = total / 20;  // 5 %
  const size_t inliers = total - outliers;
  for (size_t c = 0; c < 3; ++c) {
    const size_t count = inliers / 3 + (c < inliers % 3 ? 1 : 0);
    for (const RelativePose& p : GaussianCluster(rng, centres[c], 0.06, count)) {
      out.poses.push_back(p);
      out.outlier.push_back(0);
    }
  }
  for (size_t i = 0; i < outliers; ++i) {
    out.poses.push_back({rng.Uniform(-3, 3), rng.Uniform(-1, 2), rng.Uniform(-3, 3),
                         rng.Uniform(-geometry::kPi, geometry::kPi)});
    out.outlier.push_back(1);
  }
  // Interleave so that indices carry no label information.
  base::Rng shuffle(seed + 1);
  std::vector<size_t> order(out.poses.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  shuffle.Shuffle(order);
  Labelled mixed;
  for (size_t i : order) {
    mixed.poses.push_back(out.poses[i]);
    mixed.outlier.push_back(out.outlier[i]);
  }
  return mixed;
}

void ExpectSeparatesOutliers(const Labelled& data, const DpcResult& r) {
  size_t outliers = 0, outliers_removed = 0, inliers = 0, inliers_removed = 0;
  for (size_t i = 0; i < data.poses.size(); ++i) {
    if (data.outlier[i]) {
      ++outliers;
      outliers_removed += r.noise[i];
    } else {
      ++inliers;
      inliers_removed += r.noise[i];
    }
  }
  EXPECT_GE(outliers_removed, 0.95 * outliers) << outliers_removed << " of " << outliers;
  EXPECT_LE(inliers_removed, 0.05 * inliers) << inliers_removed << " of " << inliers;
}

TEST(DpcTest, RemovesUniformOutliersAroundGaussianClustersExact) {
  const Labelled data = ClustersWithOutliers(2000, 7);
  const DpcResult r = RunDpc(data.poses, DpcOptions{});
  ASSERT_TRUE(r.exact);
  ExpectSeparatesOutliers(data, r);
}

TEST(DpcTest, RemovesUniformOutliersAroundGaussianClustersApproximate) {
  const Labelled data = ClustersWithOutliers(6000, 11);
  const DpcResult r = RunDpc(data.poses, DpcOptions{});
  ASSERT_FALSE(r.exact);
  ExpectSeparatesOutliers(data, r);
}

TEST(DpcTest, ExactAndApproximateAgreeOnFiveThousandSamples) {
  const Labelled data = ClustersWithOutliers(5000, 3);
  ASSERT_EQ(data.poses.size(), 5000u);
  DpcOptions exact_options;
  exact_options.exact_max_samples = 5000;
  DpcOptions grid_options;
  grid_options.exact_max_samples = 0;
  const DpcResult exact = RunDpc(data.poses, exact_options);
  const DpcResult grid = RunDpc(data.poses, grid_options);
  ASSERT_TRUE(exact.exact);
  ASSERT_FALSE(grid.exact);
  EXPECT_NEAR(grid.d_c, exact.d_c, 0.02 * exact.d_c);
  double rho_error = 0, rho_total = 0;
  size_t mask_differs = 0;
  for (size_t i = 0; i < data.poses.size(); ++i) {
    rho_error += std::abs(static_cast<double>(grid.rho[i]) - exact.rho[i]);
    rho_total += exact.rho[i];
    mask_differs += grid.noise[i] != exact.noise[i];
  }
  EXPECT_LT(rho_error / rho_total, 0.03);
  EXPECT_LE(mask_differs, data.poses.size() / 200);  // <= 0.5 %
}

TEST(DpcTest, GridPathMatchesExactForTheSameCutoff) {
  // When both paths settle on the same d_c, the grid must reproduce rho and delta bit for bit: it
  // only chooses which samples to compare. 300 samples on 27 lattice points (x, z in steps of
  // 0.25; angle -(pi - 0.1), pi - 0.1 or 1.5): about 3.7 % of the pairs are duplicates, so the
  // 1.5 % quantile is 0 in both paths and both fall back to the smallest positive distance, 0.2
  // across the angle wrap, which the grid must find through its periodic angle axis.
  base::Rng rng(5);
  const double angles[3] = {-(kPi - 0.1), kPi - 0.1, 1.5};
  std::vector<RelativePose> poses;
  for (int i = 0; i < 300; ++i) {
    const double x = static_cast<double>(rng.Below(3)) * 0.25;
    const double z = static_cast<double>(rng.Below(3)) * 0.25;
    poses.push_back({x, 0, z, angles[rng.Below(3)]});
  }
  DpcOptions grid_options;
  grid_options.exact_max_samples = 0;
  const DpcResult exact = RunDpc(poses, DpcOptions{});
  const DpcResult grid = RunDpc(poses, grid_options);
  EXPECT_NEAR(exact.d_c, 0.2, 1e-12);
  ASSERT_EQ(grid.d_c, exact.d_c);
  EXPECT_THAT(grid.rho, ElementsAreArray(exact.rho));
  EXPECT_THAT(grid.delta, ElementsAreArray(exact.delta));
  EXPECT_THAT(grid.noise, ElementsAreArray(exact.noise));
  // Wrap neighbours are counted: a sample at pi - 0.1 sees its duplicates and those at -(pi - 0.1).
  for (size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].theta != kPi - 0.1) continue;
    uint32_t expected = 0;
    for (size_t j = 0; j < poses.size(); ++j) {
      if (j != i && poses[j].x == poses[i].x && poses[j].z == poses[i].z && poses[j].theta != 1.5) {
        ++expected;
      }
    }
    EXPECT_EQ(grid.rho[i], expected);
  }
}

TEST(DpcTest, DenoisePairwiseKeepsOrderAndCounts) {
  PairwisePriors raw;
  raw.dominant = "desk";
  raw.secondary = "chair";
  raw.poses = OnXAxis(kHandXs);
  raw.samples_kept = static_cast<uint32_t>(raw.poses.size());
  raw.samples_removed = 3;  // e.g. removed by an earlier stage
  const PairwisePriors out = DenoisePairwise(raw, DpcOptions{});
  EXPECT_EQ(out.dominant, "desk");
  EXPECT_EQ(out.secondary, "chair");
  ASSERT_EQ(out.poses.size(), 11u);
  for (size_t i = 0; i < 11; ++i) EXPECT_EQ(out.poses[i].x, kHandXs[i]);
  EXPECT_EQ(out.samples_kept, 11u);
  EXPECT_EQ(out.samples_removed, 5u);
}

}  // namespace
}  // namespace hl::priors
