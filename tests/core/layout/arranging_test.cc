// Geometric arranging on tiny hand-built rooms, through LayoutRoom.
#include "core/layout/arranging.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/layout/openings.h"
#include "tests/testing/fake_priors.h"
#include "tests/testing/layouts.h"
#include "tests/testing/scene_builders.h"

namespace hl::layout {
namespace {

using ::hl::testing::Door;
using ::hl::testing::FakePriors;
using ::hl::testing::LaidOutFootprint;
using ::hl::testing::LRoom;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using ::hl::testing::Window;

class ArrangingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    priors_.AddModel(MakeModel("wardrobe", "wardrobe", {1.5, 2.0, 0.6}));
    priors_.AddModel(MakeModel("cabinet", "cabinet", {0.8, 0.9, 0.5}));
    priors_.AddModel(MakeModel("bench", "bench", {1.2, 0.45, 0.4}));
    priors_.AddModel(MakeModel("tall", "bookshelf", {1.2, 2.0, 0.4}));
    priors_.AddModel(MakeModel("picture", "picture", {1.0, 0.6, 0.04}, scene::Tier::kWall));
  }
  FakePriors priors_;
  LayoutOptions options_;
};

TEST_F(ArrangingTest, LShapedRoomKeepsEveryGroupInsideAndApart) {
  scene::Room room = LRoom("L", 5, 5, 2.5, 2.5);
  for (int i = 0; i < 6; ++i)
    room.objects.push_back(MakeObject("c" + std::to_string(i), "cabinet"));
  room.objects.push_back(MakeObject("w", "wardrobe"));
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const auto& l = out->layout;
    for (size_t i = 0; i < room.objects.size(); ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " object " << i;
      EXPECT_TRUE(geometry::Contains(room.shape, LaidOutFootprint(room, l, i), 1e-6));
      for (size_t j = 0; j < i; ++j) {
        EXPECT_FALSE(
            geometry::Overlaps(LaidOutFootprint(room, l, i), LaidOutFootprint(room, l, j)));
      }
    }
  }
}

TEST_F(ArrangingTest, NoGroupEntersTheDoorClearance) {
  scene::Room room = RectRoom("door", 3, 3);
  room.openings = {Door("d", 1.0, -0.05, 2.0, 0.05)};
  for (int i = 0; i < 4; ++i)
    room.objects.push_back(MakeObject("c" + std::to_string(i), "cabinet"));
  const OpeningBlock block = MakeOpeningBlock(room, 0, -1);
  EXPECT_NEAR(block.box.half.z * 2, 1.0, 1e-9);  // as deep as the door is wide
  for (uint64_t seed = 0; seed < 30; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    for (size_t i = 0; i < room.objects.size(); ++i) {
      if (!out->layout.objects[i].placed) continue;
      EXPECT_FALSE(geometry::Overlaps(LaidOutFootprint(room, out->layout, i), block.box))
          << "seed " << seed;
    }
  }
}

TEST_F(ArrangingTest, OnlyGroupsTallerThanAWindowsMidHeightAvoidIt) {
  // The window covers most of the wall z = 0; its mid-height is 1.5 m.
  scene::Room room = RectRoom("win", 4, 3);
  room.openings = {Window("w", 0.2, -0.05, 3.8, 0.05, 0.9, 2.1)};
  room.objects = {MakeObject("t", "tall"), MakeObject("b", "bench")};
  const OpeningBlock block = MakeOpeningBlock(room, 0, options_.window_clearance_m);
  int bench_under_window = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    ASSERT_TRUE(out->layout.objects[0].placed);
    EXPECT_FALSE(geometry::Overlaps(LaidOutFootprint(room, out->layout, 0), block.box))
        << "seed " << seed;
    if (out->layout.objects[1].placed &&
        geometry::Overlaps(LaidOutFootprint(room, out->layout, 1), block.box)) {
      ++bench_under_window;
    }
  }
  EXPECT_GT(bench_under_window, 0);
}

TEST_F(ArrangingTest, UnplaceableGroupIsDiscardedAndReported) {
  // Two 1.5 m wardrobes fit on opposite walls of a 2 m x 2 m room; the third finds no pose.
  scene::Room room = RectRoom("tiny", 2, 2);
  room.objects = {MakeObject("w1", "wardrobe"), MakeObject("w2", "wardrobe"),
                  MakeObject("w3", "wardrobe")};
  auto out = LayoutRoom(room, priors_, options_, 5);
  ASSERT_TRUE(out.ok()) << out.status();
  int placed = 0;
  for (const auto& o : out->layout.objects) placed += o.placed ? 1 : 0;
  EXPECT_EQ(placed, 2);
  EXPECT_EQ(out->layout.stats.groups_discarded, 1);
  EXPECT_EQ(out->layout.stats.objects_discarded, 1);
  // It fails fast: no free span is wide enough, only the corner and flush heuristics are tried.
  EXPECT_GT(out->layout.stats.poses_tried, 0);
  EXPECT_LT(out->layout.stats.poses_tried, 100);
}

TEST_F(ArrangingTest, WallPriorsLiftTheGroupOffTheWall) {
  priors_.AddWall("cabinet", {{0.5, 0.0}});
  scene::Room room = RectRoom("lift", 4, 4);
  room.objects = {MakeObject("c", "cabinet")};
  auto out = LayoutRoom(room, priors_, options_, 2);
  ASSERT_TRUE(out.ok()) << out.status();
  const geometry::Obb box = LaidOutFootprint(room, out->layout, 0);
  // Distance from the back's midpoint to the wall behind it (the room is axis-aligned, 4 m x 4 m).
  const geometry::Vec2 z = box.AxisZ();
  const geometry::Vec2 back = box.center - z * box.half.z;
  double nearest = 1e9;
  if (z.z > 0.99) nearest = back.z;
  if (z.z < -0.99) nearest = 4 - back.z;
  if (z.x > 0.99) nearest = back.x;
  if (z.x < -0.99) nearest = 4 - back.x;
  EXPECT_NEAR(nearest, 0.5, 1e-4);
}

TEST_F(ArrangingTest, WithoutWallPriorsTheBackIsOnTheWallFacingIn) {
  scene::Room room = RectRoom("flush", 4, 4);
  room.objects = {MakeObject("c", "cabinet")};
  auto out = LayoutRoom(room, priors_, options_, 8);
  ASSERT_TRUE(out.ok()) << out.status();
  const geometry::Obb box = LaidOutFootprint(room, out->layout, 0);
  // The front (+Z) points away from the nearest wall, towards the room's centre.
  const geometry::Vec2 to_centre = geometry::Vec2{2, 2} - box.center;
  EXPECT_GT(geometry::Dot(box.AxisZ(), to_centre), 0);
  const geometry::Vec2 back = box.center - box.AxisZ() * box.half.z;
  double nearest = 1e9;
  for (size_t e = 0; e < room.shape.size(); ++e) {
    nearest = std::min(
        nearest, geometry::DistanceToSegment(back, room.shape.EdgeStart(e), room.shape.EdgeEnd(e)));
  }
  EXPECT_LT(nearest, 1e-4);
}

TEST_F(ArrangingTest, WallObjectsHangOnFreeWallSpansNotOverOpenings) {
  scene::Room room = RectRoom("hang", 3, 3);
  // Doors over most of three walls; only wall x = 0 (the last edge) has room for the picture.
  room.openings = {Door("d0", 0.3, -0.05, 2.7, 0.05), Door("d1", 2.95, 0.3, 3.05, 2.7),
                   Door("d2", 0.3, 2.95, 2.7, 3.05)};
  room.objects = {MakeObject("p", "picture")};
  room.objects[0].transform.y = 1.3;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    ASSERT_TRUE(out->layout.objects[0].placed);
    const geometry::Obb box = LaidOutFootprint(room, out->layout, 0);
    EXPECT_LT(box.center.x, 0.1);
    EXPECT_NEAR(out->layout.objects[0].transform.y, 1.3, 1e-12);
  }
}

}  // namespace
}  // namespace hl::layout
