#include "core/priors/learn.h"

#include <string>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tbb/global_control.h"
#include "tests/testing/scene_builders.h"

namespace hl::priors {
namespace {

using geometry::kPi;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using scene::Tier;
using ::testing::HasSubstr;

scene::ModelCatalog Catalog() {
  scene::ModelCatalog catalog;
  catalog.Add(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, Tier::kFloor, true));
  catalog.Add(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
  catalog.Add(MakeModel("lamp", "lamp", {0.2, 0.4, 0.2}, Tier::kSurface));
  return catalog;
}

// 60 study rooms: a desk against the south wall, a chair in front (noisy), a lamp on the desk.
// Room 13's chair stands 1.5 m off to the side facing away: the outlier DPC must remove. Room 20
// also holds an object of an unknown model; one extra room has a clockwise (invalid) polygon.
std::vector<scene::Room> Corpus() {
  base::Rng rng(99);
  std::vector<scene::Room> rooms;
  for (int i = 0; i < 60; ++i) {
    scene::Room room = RectRoom("study" + std::to_string(i), 4, 3.5);
    const double x = 1 + 2 * rng.Uniform();
    room.objects.push_back(MakeObject("desk", "desk", x, 0.32, rng.Uniform(-0.05, 0.05)));
    if (i == 13) {
      room.objects.push_back(MakeObject("chair", "chair", x + 1.5, 1.9, 0.3));
    } else {
      room.objects.push_back(MakeObject("chair", "chair", x + rng.Uniform(-0.05, 0.05),
                                        0.85 + rng.Uniform(-0.05, 0.05),
                                        kPi + rng.Uniform(-0.1, 0.1)));
    }
    room.objects.push_back(MakeObject("lamp", "lamp", x + 0.45 + rng.Uniform(-0.02, 0.02), 0.3,
                                      rng.Uniform(-0.3, 0.3), 0.75));
    if (i == 20) room.objects.push_back(MakeObject("ghost", "no_such_model", 3, 3, 0));
    rooms.push_back(room);
  }
  scene::Room bad = RectRoom("clockwise", 4, 4);
  bad.shape = geometry::Polygon({{0, 0}, {0, 4}, {4, 4}, {4, 0}});
  rooms.push_back(bad);
  return rooms;
}

TEST(LearnTest, LearnsPairwiseChainsAndWallPriorsFromHandMadeRooms) {
  const std::vector<scene::Room> rooms = Corpus();
  const LearnedPriors learned = LearnPriors(rooms, Catalog(), LearnOptions{});
  const LearnReport& r = learned.report;
  EXPECT_EQ(r.rooms, 61u);
  EXPECT_EQ(r.rooms_invalid, 1u);
  ASSERT_EQ(r.room_errors.size(), 1u);
  EXPECT_THAT(r.room_errors[0], HasSubstr("clockwise"));
  EXPECT_EQ(r.objects, 181u);
  EXPECT_EQ(r.objects_unknown_model, 1u);
  EXPECT_EQ(r.object_pairs, 120u);
  EXPECT_EQ(r.pairs, 2u);
  EXPECT_EQ(r.samples, 120u);
  EXPECT_EQ(r.samples_kept + r.samples_removed, 120u);

  ASSERT_EQ(learned.pairwise.size(), 2u);
  const PairwisePriors& chair = learned.pairwise[0];
  EXPECT_EQ(chair.dominant, "desk");
  EXPECT_EQ(chair.secondary, "chair");
  // DPC with the default thresholds also trims a few sparse samples of the noisy seat.
  EXPECT_GE(chair.samples_removed, 1u);
  EXPECT_GE(chair.poses.size(), 48u);
  for (const RelativePose& p : chair.poses) EXPECT_LT(p.x, 1.0) << "the outlier stayed";
  EXPECT_EQ(learned.pairwise[1].secondary, "lamp");

  ASSERT_EQ(learned.chains.size(), 2u);
  EXPECT_EQ(learned.chains[0].secondary, "chair");
  EXPECT_EQ(learned.chains[0].chains.size(), chair.poses.size());
  EXPECT_EQ(learned.chains[0].Capacity(), 1u);  // all chair samples share one seat
  EXPECT_EQ(r.chains, chair.poses.size() + learned.pairwise[1].poses.size());

  ASSERT_EQ(learned.wall.size(), 1u);
  EXPECT_EQ(learned.wall[0].model, "desk");
  ASSERT_EQ(learned.wall[0].samples.size(), 60u);
  for (const WallSample& s : learned.wall[0].samples) {
    EXPECT_NEAR(s.distance, 0.02, 0.02);  // back 2 cm off the wall, up to 3 cm with the turn
    EXPECT_LE(std::abs(s.orientation), 0.05 + 1e-12);
  }
  EXPECT_EQ(r.wall_priors, 1u);
  EXPECT_EQ(r.wall_samples, 60u);
  EXPECT_GE(r.total_s, 0);
}

TEST(LearnTest, MinSupportAppliesToModelPairs) {
  LearnOptions options;
  options.min_support = 61;
  const LearnedPriors learned = LearnPriors(Corpus(), Catalog(), options);
  EXPECT_TRUE(learned.pairwise.empty());
  EXPECT_EQ(learned.report.model_pairs_seen, 2u);
  EXPECT_EQ(learned.report.model_pairs_below_support, 2u);
}

TEST(LearnTest, SameOutputWithOneThreadAndAgain) {
  const std::vector<scene::Room> rooms = Corpus();
  const LearnedPriors a = LearnPriors(rooms, Catalog(), LearnOptions{});
  const LearnedPriors b = LearnPriors(rooms, Catalog(), LearnOptions{});
  LearnedPriors one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = LearnPriors(rooms, Catalog(), LearnOptions{});
  }
  for (const LearnedPriors* other : std::vector<const LearnedPriors*>{&b, &one}) {
    ASSERT_EQ(a.pairwise.size(), other->pairwise.size());
    for (size_t i = 0; i < a.pairwise.size(); ++i) {
      EXPECT_EQ(a.pairwise[i].poses, other->pairwise[i].poses);
      EXPECT_EQ(a.chains[i].chains, other->chains[i].chains);
    }
    ASSERT_EQ(a.wall.size(), other->wall.size());
    for (size_t i = 0; i < a.wall.size(); ++i) {
      ASSERT_EQ(a.wall[i].samples.size(), other->wall[i].samples.size());
      for (size_t s = 0; s < a.wall[i].samples.size(); ++s) {
        EXPECT_EQ(a.wall[i].samples[s].distance, other->wall[i].samples[s].distance);
        EXPECT_EQ(a.wall[i].samples[s].orientation, other->wall[i].samples[s].orientation);
      }
    }
  }
}

}  // namespace
}  // namespace hl::priors
