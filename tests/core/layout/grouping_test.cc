#include "core/layout/grouping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>

namespace hl::layout {
namespace {

GroupingNode Node(const std::string& model, const std::string& category, bool dominant,
                  double area = 1) {
  return {model, category, dominant, true, area};
}

TEST(CoherentGroupingTest, TwoBedsWithPriorsForEachOtherStayTwoGroups) {
  const std::vector<GroupingNode> nodes = {Node("bedA", "bed", true, 4),
                                           Node("bedB", "bed", true, 4)};
  const std::vector<GroupingEdge> edges = {{0, 1, 1}, {1, 0, 1}};
  base::Rng rng(7);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.parent[0], -1);
  EXPECT_EQ(g.parent[1], -1);
  EXPECT_EQ(g.groups.size(), 2u);
}

TEST(CoherentGroupingTest, CopiesOfASelfRelatedModelAreSeparateGroups) {
  const std::vector<GroupingNode> nodes = {Node("table", "table", true),
                                           Node("table", "table", true)};
  const std::vector<GroupingEdge> edges = {{0, 1, 2}, {1, 0, 2}};
  base::Rng rng(1);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.groups.size(), 2u);
}

TEST(CoherentGroupingTest, HierarchyCoffeeTableTvStandTv) {
  // 0 coffee table -> TV stand, sofa, rug; 1 TV stand -> TV and a prior back to the coffee table.
  const std::vector<GroupingNode> nodes = {
      Node("ct", "coffee table", true, 0.7), Node("stand", "tv stand", true, 0.8),
      Node("tv", "tv", false), Node("sofa", "sofa", true, 1.8), Node("rug", "rug", false)};
  const std::vector<GroupingEdge> edges = {{0, 1, 1}, {0, 3, 1}, {0, 4, 1}, {1, 2, 1}, {1, 0, 1}};
  base::Rng rng(3);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.parent[0], -1);
  EXPECT_EQ(g.parent[1], 0);
  EXPECT_EQ(g.parent[2], 1);
  EXPECT_EQ(g.parent[3], 0);
  ASSERT_EQ(g.groups.size(), 1u);
  EXPECT_EQ(g.groups[0].members, (std::vector<int>{0, 1, 3, 4, 2}));
}

TEST(CoherentGroupingTest, CapacityLimitsCopiesPerDominant) {
  // One table taking at most 4 chairs; 6 chairs: 4 join, 2 stay alone.
  std::vector<GroupingNode> nodes = {Node("table", "dining table", true)};
  std::vector<GroupingEdge> edges;
  for (int i = 1; i <= 6; ++i) {
    nodes.push_back(Node("chair", "chair", false));
    edges.push_back({0, i, 4});
  }
  base::Rng rng(11);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.children[0].size(), 4u);
  EXPECT_EQ(g.groups.size(), 3u);
}

TEST(CoherentGroupingTest, OnePerDistinctModelWithoutChains) {
  // Two identical lamps, capacity 1 each at one desk: only one joins.
  const std::vector<GroupingNode> nodes = {Node("desk", "desk", true), Node("lamp", "lamp", false),
                                           Node("lamp", "lamp", false),
                                           Node("chair", "chair", false)};
  const std::vector<GroupingEdge> edges = {{0, 1, 1}, {0, 2, 1}, {0, 3, 1}};
  base::Rng rng(5);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.children[0].size(), 2u);
  EXPECT_EQ(g.groups.size(), 2u);
}

TEST(CoherentGroupingTest, RandomChoiceAmongDominantsIsSeededAndBalancedByCapacity) {
  // Two tables with capacity 2 each and 4 chairs: every seed gives 2 + 2, seeds differ in who goes
  // where.
  std::vector<GroupingNode> nodes = {Node("t1", "table", true), Node("t2", "table", true)};
  std::vector<GroupingEdge> edges;
  for (int i = 2; i < 6; ++i) {
    nodes.push_back(Node("chair", "chair", false));
    edges.push_back({0, i, 2});
    edges.push_back({1, i, 2});
  }
  std::vector<std::vector<int>> seen;
  for (uint64_t seed = 0; seed < 16; ++seed) {
    base::Rng rng(seed), again(seed);
    const Grouping g = BuildCoherentGroups(nodes, edges, rng);
    const Grouping h = BuildCoherentGroups(nodes, edges, again);
    EXPECT_EQ(g.parent, h.parent);
    EXPECT_EQ(g.children[0].size(), 2u);
    EXPECT_EQ(g.children[1].size(), 2u);
    if (std::find(seen.begin(), seen.end(), g.parent) == seen.end()) seen.push_back(g.parent);
  }
  EXPECT_GT(seen.size(), 1u);
}

TEST(CoherentGroupingTest, NonGroupableObjectsStayAlone) {
  std::vector<GroupingNode> nodes = {Node("bed", "bed", true), Node("pic", "picture", false)};
  nodes[1].groupable = false;
  const std::vector<GroupingEdge> edges = {{0, 1, 1}};
  base::Rng rng(2);
  const Grouping g = BuildCoherentGroups(nodes, edges, rng);
  EXPECT_EQ(g.parent[1], -1);
  EXPECT_EQ(g.groups.size(), 2u);
}

TEST(PriorCoherenceTest, RepeatedSpotsAreCoherentScatteredPosesAreNot) {
  priors::PairwisePriors nightstands;
  for (int i = 0; i < 10; ++i) {
    const double noise = 0.01 * (i % 3);
    nightstands.poses.push_back({(i % 2 ? 1.1 : -1.1) + noise, 0, -0.75 - noise, 0});
  }
  EXPECT_DOUBLE_EQ(PriorCoherence(nightstands), 1.0);
  priors::PairwisePriors scattered;
  for (int i = 0; i < 20; ++i)
    scattered.poses.push_back({-2.0 + 0.37 * i, 0, 1.0 + 0.29 * (i % 7), 0.4 * i});
  EXPECT_LT(PriorCoherence(scattered), 0.2);
  EXPECT_EQ(PriorCoherence(priors::PairwisePriors{}), 0.0);
}

// The definition PriorCoherence implements, written plainly: cells as tuples.
double CoherenceByDefinition(const priors::PairwisePriors& priors) {
  const size_t k = std::min<size_t>(priors.poses.size(), 256);
  if (k == 0) return 0;
  using Cell = std::tuple<int64_t, int64_t, int64_t>;
  std::map<Cell, size_t> counts;
  for (size_t i = 0; i < k; ++i) {
    const priors::RelativePose& p = priors.poses[i];
    const int64_t turn = std::lround(p.theta / (geometry::kPi / 4));
    ++counts[{static_cast<int64_t>(std::floor(p.x / 0.25)),
              static_cast<int64_t>(std::floor(p.z / 0.25)), ((turn % 8) + 8) % 8}];
  }
  size_t dense = 0;
  for (const auto& [c, count] : counts) {
    size_t around = 0;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dz = -1; dz <= 1; ++dz) {
        auto it = counts.find({std::get<0>(c) + dx, std::get<1>(c) + dz, std::get<2>(c)});
        if (it != counts.end()) around += it->second;
      }
    }
    if (around >= 3) dense += count;
  }
  return static_cast<double>(dense) / static_cast<double>(k);
}

TEST(PriorCoherenceTest, EqualsItsDefinitionOnRandomPriors) {
  base::Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    priors::PairwisePriors p;
    const int n = static_cast<int>(rng.Uniform(0, 300));
    // Clustered, spread, negative and far poses, headings past +-pi.
    const double spread = trial % 4 == 0 ? 50.0 : (trial % 4 == 1 ? 3.0 : 0.4);
    const double cx = rng.Uniform(-5, 5), cz = rng.Uniform(-5, 5);
    for (int i = 0; i < n; ++i) {
      p.poses.push_back({cx + rng.Uniform(-spread, spread), 0, cz + rng.Uniform(-spread, spread),
                         rng.Uniform(-7, 7)});
    }
    ASSERT_EQ(PriorCoherence(p), CoherenceByDefinition(p)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace hl::layout
