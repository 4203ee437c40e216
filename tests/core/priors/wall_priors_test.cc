#include "core/priors/wall_priors.h"

#include <vector>

#include "core/geometry/geometry.h"
#include "gtest/gtest.h"
#include "tests/testing/scene_builders.h"

namespace hl::priors {
namespace {

using geometry::kPi;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using scene::Tier;

// A 1.6 m x 2 m bed: its back (local -z) lies 1 m behind its centre.
const scene::Model kBed = MakeModel("bed", "bed", {1.6, 0.5, 2.0}, Tier::kFloor, true);

TEST(WallPriorsTest, BackAgainstTheSouthWallFacingIn) {
  const scene::Room room = RectRoom("r", 4, 4);
  // Centre z = 1.3, back at z = 0.3: 0.3 m from edge 0 (z = 0), whose inward normal is +z.
  const auto s = WallSampleOf(room, MakeObject("b", "bed", 2, 1.3, 0), kBed.bbox);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->distance, 0.3, 1e-12);
  EXPECT_NEAR(s->orientation, 0, 1e-12);
}

TEST(WallPriorsTest, TurnedBedUsesTheEastWallAndItsOffset) {
  const scene::Room room = RectRoom("r", 4, 4);
  // theta = -pi/2: the front points to -x, the back to +x. Centre x = 2.9: back at x = 3.9, 0.1 m
  // from the wall x = 4 whose inward normal (-1, 0) has direction angle atan2(-1, 0) = -pi/2.
  auto s = WallSampleOf(room, MakeObject("b", "bed", 2.9, 2, -kPi / 2), kBed.bbox);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->distance, 0.1, 1e-12);
  EXPECT_NEAR(s->orientation, 0, 1e-12);
  // Turned a further 0.2 rad: same wall, orientation offset 0.2.
  s = WallSampleOf(room, MakeObject("b", "bed", 2.9, 2, -kPi / 2 + 0.2), kBed.bbox);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->orientation, 0.2, 1e-12);
  EXPECT_NEAR(s->distance, 4 - (2.9 + std::cos(0.2)), 1e-12);
}

TEST(WallPriorsTest, BackPokingThroughTheWallCountsAsZero) {
  const scene::Room room = RectRoom("r", 4, 4);
  const auto s = WallSampleOf(room, MakeObject("b", "bed", 2, 0.9, 0), kBed.bbox);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->distance, 0);
}

TEST(WallPriorsTest, PerDominantModelSortedAndSubsampledDeterministically) {
  scene::ModelCatalog catalog;
  catalog.Add(kBed);
  catalog.Add(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, Tier::kFloor, true));
  catalog.Add(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
  std::vector<scene::Room> rooms;
  for (int i = 0; i < 300; ++i) {
    scene::Room room = RectRoom("r" + std::to_string(i), 5, 5);
    // Bed i stands i mm off the wall, so every sample is distinct and ordered by room.
    room.objects = {MakeObject("b", "bed", 2, 1.0 + 0.001 * i, 0),
                    MakeObject("c", "chair", 4, 4, 0)};
    if (i < 3) room.objects.push_back(MakeObject("d", "desk", 4, 0.3, 0));
    rooms.push_back(room);
  }
  WallPriorOptions options;
  const std::vector<WallPriors> wall = ExtractWallPriors(rooms, catalog, options);
  ASSERT_EQ(wall.size(), 2u);  // chairs are not dominant
  EXPECT_EQ(wall[0].model, "bed");
  EXPECT_EQ(wall[1].model, "desk");
  EXPECT_EQ(wall[1].samples.size(), 3u);
  ASSERT_EQ(wall[0].samples.size(), 256u);
  for (size_t i = 1; i < wall[0].samples.size(); ++i) {
    EXPECT_LT(wall[0].samples[i - 1].distance, wall[0].samples[i].distance);  // corpus order
  }
  const std::vector<WallPriors> again = ExtractWallPriors(rooms, catalog, options);
  for (size_t i = 0; i < 256; ++i) {
    EXPECT_EQ(again[0].samples[i].distance, wall[0].samples[i].distance);
  }
  options.max_wall_samples = 0;
  EXPECT_EQ(ExtractWallPriors(rooms, catalog, options)[0].samples.size(), 300u);
}

}  // namespace
}  // namespace hl::priors
