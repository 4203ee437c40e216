#include "core/priors/relative_poses.h"

#include <vector>

#include "core/geometry/geometry.h"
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

scene::ModelCatalog Catalog() {
  scene::ModelCatalog catalog;
  catalog.Add(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, Tier::kFloor, true));
  catalog.Add(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
  catalog.Add(MakeModel("lamp", "lamp", {0.2, 0.4, 0.2}, Tier::kSurface));
  catalog.Add(MakeModel("bed", "bed", {1.6, 0.5, 2.0}, Tier::kFloor, true));
  return catalog;
}

const PairwisePriors* Find(const RelativePoseSet& set, const std::string& a, const std::string& b) {
  for (const PairwisePriors& p : set.pairs) {
    if (p.dominant == a && p.secondary == b) return &p;
  }
  return nullptr;
}

TEST(RelativePosesTest, PoseInTheDominantsFrameScaledPerAxis) {
  // Desk at (1, 2) turned by pi/2 (its front, local +z, points to world +x; its local +x points
  // to world -z), scaled 2x along its x. The chair 1 m towards world +z is 1 m along local -x:
  // (-1, 0) before scaling, (-0.5, 0) after; it faces world -x: theta = wrap(-pi/2 - pi/2) = pi.
  // The lamp stands 0.75 m up, 0.5 m towards world +x: local (0, 0.5).
  scene::Object desk = MakeObject("d", "desk", 1, 2, kPi / 2, 0, scene::Vec3{2, 1.5, 1});
  const RelativePose chair = RelativePoseOf(desk, MakeObject("c", "chair", 1, 3, -kPi / 2));
  EXPECT_NEAR(chair.x, -0.5, 1e-12);
  EXPECT_NEAR(chair.y, 0, 1e-12);
  EXPECT_NEAR(chair.z, 0, 1e-12);
  EXPECT_NEAR(chair.theta, kPi, 1e-12);
  const RelativePose lamp = RelativePoseOf(desk, MakeObject("l", "lamp", 1.5, 2, kPi / 2, 0.75));
  EXPECT_NEAR(lamp.x, 0, 1e-12);
  EXPECT_NEAR(lamp.y, 0.5, 1e-12);  // 0.75 / scale.y 1.5
  EXPECT_NEAR(lamp.z, 0.5, 1e-12);
  EXPECT_NEAR(lamp.theta, 0, 1e-12);
}

TEST(RelativePosesTest, ExtractsPairsFromAHandMadeRoom) {
  scene::Room room = RectRoom("r", 8, 6);
  room.objects = {
      MakeObject("desk1", "desk", 2, 2, 0),
      MakeObject("chair1", "chair", 2, 2.6, kPi),  // in front of the desk
      MakeObject("lamp1", "lamp", 2.4, 2, 0, 0.75),
      MakeObject("bed1", "bed", 4.5, 2, 0),           // 2.5 m away: a pair both ways
      MakeObject("far", "chair", 7.5, 5.5, 0),        // > 3 m from both dominants
      MakeObject("ghost", "unknown_model", 2, 3, 0),  // not in the catalog
  };
  const scene::ModelCatalog catalog = Catalog();
  RelativePoseOptions options;
  options.min_support = 1;
  const RelativePoseSet set = ExtractRelativePoses(absl::MakeConstSpan(&room, 1), catalog, options);

  EXPECT_EQ(set.stats.rooms, 1u);
  EXPECT_EQ(set.stats.objects, 6u);
  EXPECT_EQ(set.stats.objects_unknown_model, 1u);
  // desk -> chair1, lamp1, bed1; bed -> desk1, chair1 (dist sqrt(6.25+0.36) < 3), lamp1.
  EXPECT_EQ(set.stats.object_pairs, 6u);
  ASSERT_EQ(set.pairs.size(), 6u);
  // Sorted by (dominant, secondary).
  EXPECT_EQ(set.pairs[0].dominant, "bed");
  EXPECT_EQ(set.pairs[0].secondary, "chair");
  EXPECT_EQ(set.pairs[1].secondary, "desk");
  EXPECT_EQ(set.pairs[2].secondary, "lamp");
  EXPECT_EQ(set.pairs[3].dominant, "desk");
  EXPECT_EQ(set.pairs[3].secondary, "bed");

  const PairwisePriors* chair = Find(set, "desk", "chair");
  ASSERT_NE(chair, nullptr);
  ASSERT_EQ(chair->poses.size(), 1u);
  EXPECT_NEAR(chair->poses[0].x, 0, 1e-12);
  EXPECT_NEAR(chair->poses[0].z, 0.6, 1e-12);
  EXPECT_NEAR(chair->poses[0].theta, kPi, 1e-12);
  EXPECT_EQ(chair->samples_kept, 1u);

  const PairwisePriors* bed_desk = Find(set, "bed", "desk");
  ASSERT_NE(bed_desk, nullptr);
  EXPECT_NEAR(bed_desk->poses[0].x, -2.5, 1e-12);
  EXPECT_EQ(Find(set, "chair", "desk"), nullptr);  // chairs are not dominant
}

TEST(RelativePosesTest, DropsPairsBelowMinSupportAndKeepsRoomOrder) {
  std::vector<scene::Room> rooms;
  for (int i = 0; i < 6; ++i) {
    scene::Room room = RectRoom("r" + std::to_string(i), 5, 5);
    room.objects = {MakeObject("d", "desk", 2, 2, 0),
                    MakeObject("c", "chair", 2, 2.5 + 0.01 * i, kPi)};
    if (i < 4) room.objects.push_back(MakeObject("l", "lamp", 2.3, 2, 0, 0.75));
    rooms.push_back(room);
  }
  const RelativePoseSet set = ExtractRelativePoses(rooms, Catalog(), RelativePoseOptions{});
  ASSERT_EQ(set.pairs.size(), 1u);  // desk-lamp seen 4 < 5 times
  EXPECT_EQ(set.stats.model_pairs, 2u);
  EXPECT_EQ(set.stats.model_pairs_below_support, 1u);
  const PairwisePriors& chair = set.pairs[0];
  ASSERT_EQ(chair.poses.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(chair.poses[i].z, 0.5 + 0.01 * i, 1e-12);
}

TEST(RelativePosesTest, SameOutputWithOneThread) {
  std::vector<scene::Room> rooms;
  for (int i = 0; i < 200; ++i) {
    scene::Room room = RectRoom("r" + std::to_string(i), 6, 6);
    room.objects = {MakeObject("d", "desk", 1 + 0.01 * i, 2, 0.01 * i),
                    MakeObject("c", "chair", 1.2, 2.6, kPi - 0.02 * i),
                    MakeObject("b", "bed", 3, 3, 0.5)};
    rooms.push_back(room);
  }
  const RelativePoseSet many = ExtractRelativePoses(rooms, Catalog(), RelativePoseOptions{});
  RelativePoseSet one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = ExtractRelativePoses(rooms, Catalog(), RelativePoseOptions{});
  }
  ASSERT_EQ(many.pairs.size(), one.pairs.size());
  for (size_t i = 0; i < many.pairs.size(); ++i) {
    EXPECT_EQ(many.pairs[i].dominant, one.pairs[i].dominant);
    EXPECT_EQ(many.pairs[i].secondary, one.pairs[i].secondary);
    EXPECT_EQ(many.pairs[i].poses, one.pairs[i].poses);
  }
}

}  // namespace
}  // namespace hl::priors
