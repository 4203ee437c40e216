// Issue 4's acceptance test on a smaller set: corpus rooms re-laid out with priors learnt from a
// disjoint corpus (another seed), checked with the design-7 metrics.
#include <gtest/gtest.h>

#include <memory>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/eval/metrics.h"
#include "core/layout/in_process.h"
#include "core/priors/learn.h"
#include "store/prior_store.h"
#include "tests/pipeline/pipeline_test_helpers.h"

namespace hl::layout {
namespace {

constexpr int kLearnRooms = 600;
constexpr int kTestRooms = 200;

std::unique_ptr<store::PriorStore> StoreFromCorpus(const corpus::Corpus& c) {
  std::unique_ptr<store::PriorStore> s = testing::StoreOfLearnedPriors(
      c, priors::LearnPriors(c.rooms, c.catalog, priors::LearnOptions{}));
  EXPECT_TRUE(s->PutMeta({1, "corpus seed 101", ""}).ok());
  return s;
}

struct LayoutRun {
  std::vector<eval::RoomMetrics> metrics;
  std::vector<double> crowding;
  int hyper_used = 0;
  int groups_degraded = 0;  // groups whose members collided (split off) or that shed a secondary
};

LayoutRun LayOut(const corpus::Corpus& rooms, store::PriorStore& s, HyperMode mode) {
  LayoutRun run;
  LayoutOptions options;
  options.hyper = mode;
  for (const scene::Room& room : rooms.rooms) {
    absl::StatusOr<scene::RoomLayout> layout = LayoutRoomInProcess(
        room, s, &s, options, priors::HyperOptions{}, base::SeedFor(7, room.id, 0));
    EXPECT_TRUE(layout.ok()) << layout.status();
    if (!layout.ok()) continue;
    run.metrics.push_back(eval::EvaluateRoom(room, *layout, &rooms.catalog));
    run.crowding.push_back(layout->stats.crowding);
    run.hyper_used += layout->stats.hyper_used;
    run.groups_degraded += layout->stats.groups_degraded;
  }
  return run;
}

TEST(CorpusAcceptanceTest, ReLayoutWithPriorsFromADisjointCorpus) {
  const corpus::Corpus learn_corpus = corpus::GenerateCorpus({kLearnRooms, 101});
  const corpus::Corpus test_corpus = corpus::GenerateCorpus({kTestRooms, 202});
  std::unique_ptr<store::PriorStore> s = StoreFromCorpus(learn_corpus);

  const LayoutRun with_hyper = LayOut(test_corpus, *s, HyperMode::kWait);
  ASSERT_EQ(with_hyper.metrics.size(), test_corpus.rooms.size());
  EXPECT_GT(with_hyper.hyper_used, 0);
  int furniture = 0, placed = 0;
  for (size_t i = 0; i < with_hyper.metrics.size(); ++i) {
    const eval::RoomMetrics& m = with_hyper.metrics[i];
    EXPECT_EQ(m.oob, 0) << m.room_id;
    EXPECT_EQ(m.col_between_groups, 0) << m.room_id;
    EXPECT_EQ(m.doors_blocked, 0) << m.room_id;
    if (with_hyper.crowding[i] < 0.35) {
      furniture += m.furniture;
      placed += m.placed;
    }
  }
  ASSERT_GT(furniture, 0);
  const double placed_share = static_cast<double>(placed) / furniture;
  EXPECT_GE(placed_share, 0.98);

  const LayoutRun off = LayOut(test_corpus, *s, HyperMode::kOff);
  const eval::TotalMetrics hyper_total = eval::Summarize(with_hyper.metrics);
  const eval::TotalMetrics off_total = eval::Summarize(off.metrics);
  // Without hyper-relations, independent pairwise draws put siblings on one another; the engine
  // splits such a member off its group (a degraded group) rather than leave the collision. With
  // hyper-relations no sibling collides and no more groups degrade than without.
  EXPECT_EQ(hyper_total.sibling_collisions, 0);
  EXPECT_LE(with_hyper.groups_degraded, off.groups_degraded);
  std::printf(
      "placed (crowding < 0.35) %.4f; sibling collisions: hyper %d, off %d; degraded groups: "
      "hyper %d, off %d\n",
      placed_share, hyper_total.sibling_collisions, off_total.sibling_collisions,
      with_hyper.groups_degraded, off.groups_degraded);
}

}  // namespace
}  // namespace hl::layout
