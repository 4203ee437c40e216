#include "core/priors/pattern_chains.h"

#include <algorithm>
#include <set>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "gtest/gtest.h"
#include "tbb/global_control.h"
#include "tests/testing/scene_builders.h"

namespace hl::priors {
namespace {

using geometry::kPi;
using ::hl::testing::MakeModel;

const scene::Model kChair = MakeModel("chair", "chair", {0.5, 0.9, 0.5});

// Chairs around a 1.6 m x 0.9 m dining table: two per long side and one per end, each seat
// observed 4 times with a few centimetres of noise. Copies at one seat overlap each other, so a
// chain holds at most one per seat: capacity 6.
PairwisePriors DiningChairs() {
  PairwisePriors p;
  p.dominant = "table";
  p.secondary = "chair";
  const RelativePose seats[6] = {{-0.4, 0, 0.75, kPi},  {0.4, 0, 0.75, kPi},
                                 {-0.4, 0, -0.75, 0},   {0.4, 0, -0.75, 0},
                                 {1.1, 0, 0, -kPi / 2}, {-1.1, 0, 0, kPi / 2}};
  base::Rng rng(17);
  for (int copy = 0; copy < 4; ++copy) {
    for (const RelativePose& s : seats) {
      p.poses.push_back({s.x + rng.Uniform(-0.03, 0.03), 0, s.z + rng.Uniform(-0.03, 0.03),
                         s.theta + rng.Uniform(-0.1, 0.1)});
    }
  }
  p.samples_kept = static_cast<uint32_t>(p.poses.size());
  return p;
}

geometry::Obb FootprintOf(const RelativePose& pose) {
  return scene::Footprint(kChair.bbox, {1, 1, 1}, pose);
}

TEST(PatternChainsTest, OneChainPerStartingPriorWithoutOverlaps) {
  const PairwisePriors priors = DiningChairs();
  const ChainOptions options;
  const PatternChains chains = BuildPatternChains(priors, kChair, options, 42);
  EXPECT_EQ(chains.dominant, "table");
  EXPECT_EQ(chains.secondary, "chair");
  ASSERT_EQ(chains.chains.size(), priors.poses.size());

  std::set<uint32_t> used;
  for (size_t i = 0; i < chains.chains.size(); ++i) {
    const std::vector<uint32_t>& chain = chains.chains[i];
    ASSERT_FALSE(chain.empty());
    EXPECT_EQ(chain[0], i);
    used.insert(chain.begin(), chain.end());
    // No two copies overlap, with the chain gap kept between them.
    for (size_t a = 0; a < chain.size(); ++a) {
      for (size_t b = a + 1; b < chain.size(); ++b) {
        EXPECT_NE(chain[a], chain[b]);
        EXPECT_FALSE(geometry::Overlaps(FootprintOf(priors.poses[chain[a]]),
                                        FootprintOf(priors.poses[chain[b]]),
                                        options.chain_gap_m - 1e-9))
            << "chain " << i << ": priors " << chain[a] << " and " << chain[b];
      }
    }
    // Maximal: every prior left out collides with some member.
    for (uint32_t j = 0; j < priors.poses.size(); ++j) {
      if (std::find(chain.begin(), chain.end(), j) != chain.end()) continue;
      bool blocked = false;
      for (uint32_t m : chain) {
        blocked |= geometry::Overlaps(FootprintOf(priors.poses[m]), FootprintOf(priors.poses[j]),
                                      options.chain_gap_m);
      }
      EXPECT_TRUE(blocked) << "chain " << i << " could still take prior " << j;
    }
  }
  EXPECT_EQ(used.size(), priors.poses.size());  // every prior is used
  EXPECT_EQ(chains.Capacity(), 6u);
}

TEST(PatternChainsTest, GapSeparatesCopiesThatWouldTouch) {
  // Two seats 0.52 m apart (centres) with 0.5 m chairs: 2 cm apart, closer than the 5 cm gap.
  PairwisePriors p;
  p.dominant = "bench";
  p.secondary = "chair";
  p.poses = {{0, 0, 0, 0}, {0.52, 0, 0, 0}};
  EXPECT_EQ(BuildPatternChains(p, kChair, ChainOptions{}, 1).Capacity(), 1u);
  ChainOptions tight;
  tight.chain_gap_m = 0.01;
  EXPECT_EQ(BuildPatternChains(p, kChair, tight, 1).Capacity(), 2u);
}

TEST(PatternChainsTest, DeterministicForSeedAndThreadCount) {
  const PairwisePriors priors = DiningChairs();
  const PatternChains a = BuildPatternChains(priors, kChair, ChainOptions{}, 9);
  const PatternChains b = BuildPatternChains(priors, kChair, ChainOptions{}, 9);
  EXPECT_EQ(a.chains, b.chains);
  PatternChains one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = BuildPatternChains(priors, kChair, ChainOptions{}, 9);
  }
  EXPECT_EQ(a.chains, one.chains);
  // A different seed explores different orders (24 chains of up to 6 random picks).
  EXPECT_NE(a.chains, BuildPatternChains(priors, kChair, ChainOptions{}, 10).chains);
}

TEST(PatternChainsTest, EmptyPriorsGiveNoChains) {
  PairwisePriors p;
  p.dominant = "table";
  p.secondary = "chair";
  const PatternChains chains = BuildPatternChains(p, kChair, ChainOptions{}, 1);
  EXPECT_TRUE(chains.chains.empty());
  EXPECT_EQ(chains.Capacity(), 0u);
}

}  // namespace
}  // namespace hl::priors
