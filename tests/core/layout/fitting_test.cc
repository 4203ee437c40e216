// Groups that fit (issue 9): union footprints, shedding secondaries instead of dropping groups,
// tiers from the category table, the open side facing the room and failing fast. Through
// LayoutRoom on tiny hand-built rooms.
#include <gtest/gtest.h>

#include <cmath>

#include "core/layout/arranging.h"
#include "core/layout/engine.h"
#include "core/layout/openings.h"
#include "tests/testing/fake_priors.h"
#include "tests/testing/layouts.h"
#include "tests/testing/scene_builders.h"

namespace hl::layout {
namespace {

using ::hl::testing::Door;
using ::hl::testing::FakePriors;
using ::hl::testing::LaidOutFootprint;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;

constexpr double kPi = geometry::kPi;

scene::Room PolygonRoom(const std::string& id, std::vector<geometry::Vec2> vertices) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon(std::move(vertices));
  return room;
}

// Every placed object inside the room, clear of the door clearances, and no two placed floor
// objects of different groups overlapping.
void ExpectClean(const scene::Room& room, const scene::RoomLayout& l, uint64_t seed) {
  const std::vector<OpeningBlock> blocks = MakeOpeningBlocks(room, -1, 0.4);
  for (size_t i = 0; i < room.objects.size(); ++i) {
    if (!l.objects[i].placed) continue;
    const geometry::Obb fi = LaidOutFootprint(room, l, i);
    EXPECT_TRUE(geometry::Contains(room.shape, fi, 1e-6)) << "seed " << seed << " object " << i;
    for (const OpeningBlock& b : blocks) {
      if (b.kind != scene::OpeningKind::kDoor) continue;
      EXPECT_FALSE(geometry::Overlaps(fi, b.box)) << "seed " << seed << " object " << i;
    }
    for (size_t j = 0; j < i; ++j) {
      if (!l.objects[j].placed || l.objects[i].group_id == l.objects[j].group_id) continue;
      EXPECT_FALSE(geometry::Overlaps(fi, LaidOutFootprint(room, l, j)))
          << "seed " << seed << " objects " << j << ", " << i;
    }
  }
}

class FittingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.min_coherence = 0;  // the hand-made priors hold one pose per spot
    // A 1.2 m x 2.0 m bed; 0.5 m x 0.45 m nightstands flank its head: the group spans 2.3 m.
    priors_.AddModel(MakeModel("bed", "double_bed", {1.2, 0.9, 2.0}, scene::Tier::kFloor, true));
    priors_.AddModel(MakeModel("nightstand", "nightstand", {0.5, 0.5, 0.45}));
    priors_.AddPairwise("bed", "nightstand", {{-0.9, 0, -0.775, 0}, {0.9, 0, -0.775, 0}});
    priors_.AddChains("bed", "nightstand", {{0, 1}, {1, 0}});
  }

  FakePriors priors_;
  LayoutOptions options_;
};

TEST_F(FittingTest, BedWithNightstandsFitsAnLShapedRoomAsAUnionFootprint) {
  // The notch (x < 0.8, z > 1) leaves room for a nightstand under it but not for the bed: the
  // group's bounding rectangle fits nowhere, its union footprint fits against the wall z = 0.
  const scene::Room base =
      PolygonRoom("L", {{0, 0}, {2.6, 0}, {2.6, 3}, {0.8, 3}, {0.8, 1}, {0, 1}});
  scene::Room room = base;
  room.objects = {MakeObject("b", "bed"), MakeObject("n1", "nightstand"),
                  MakeObject("n2", "nightstand")};
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    for (size_t i = 0; i < room.objects.size(); ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " object " << i;
    }
    EXPECT_EQ(l.stats.groups_degraded, 0) << "seed " << seed;
    EXPECT_EQ(l.objects[1].group_id, l.objects[0].group_id);
    EXPECT_EQ(l.objects[2].group_id, l.objects[0].group_id);
    ExpectClean(room, l, seed);
  }
}

TEST_F(FittingTest, BedInACrowdedRoomShedsANightstandInsteadOfBeingDropped) {
  // 2.2 m x 2.25 m: the 2.3 m group fits on no wall; the bed with one nightstand (1.75 m) does.
  scene::Room room = RectRoom("small", 2.2, 2.25);
  room.objects = {MakeObject("b", "bed"), MakeObject("n1", "nightstand"),
                  MakeObject("n2", "nightstand")};
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ASSERT_TRUE(l.objects[0].placed) << "seed " << seed;
    EXPECT_TRUE(l.objects[1].placed || l.objects[2].placed) << "seed " << seed;
    EXPECT_EQ(l.stats.groups_degraded, 1) << "seed " << seed;
    EXPECT_LE(l.stats.objects_discarded, 1) << "seed " << seed;
    ExpectClean(room, l, seed);
  }
}

TEST_F(FittingTest, AShedNightstandIsPlacedOnItsOwn) {
  // 1.9 m x 3.4 m: the 2.3 m group fits on no wall (the long walls leave 1.9 m for the 2 m bed);
  // the bed with one nightstand stands against a short wall, the other nightstand by the far one.
  scene::Room room = RectRoom("long", 1.9, 3.4);
  room.objects = {MakeObject("b", "bed"), MakeObject("n1", "nightstand"),
                  MakeObject("n2", "nightstand")};
  int alone = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    for (size_t i = 0; i < room.objects.size(); ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " object " << i;
    }
    alone += l.stats.objects_alone;
    if (l.stats.objects_alone > 0) {
      EXPECT_EQ(l.stats.groups_degraded, 1);
      // The nightstand on its own has no parent and a group of its own.
      int own = 0;
      for (int i = 1; i <= 2; ++i) {
        if (l.objects[i].group_id != l.objects[0].group_id) {
          ++own;
          EXPECT_TRUE(l.objects[i].parent_id.empty());
        }
      }
      EXPECT_EQ(own, l.stats.objects_alone);
    }
    ExpectClean(room, l, seed);
  }
  EXPECT_GT(alone, 0);
}

TEST_F(FittingTest, ADominantIsDiscardedOnlyWhenItDoesNotFitAlone) {
  // The bed alone is 2.0 m deep; the room is 1.8 m deep and 1.8 m wide: nothing holds the bed,
  // both nightstands are placed on their own.
  scene::Room room = RectRoom("tiny", 1.8, 1.8);
  room.objects = {MakeObject("b", "bed"), MakeObject("n1", "nightstand"),
                  MakeObject("n2", "nightstand")};
  auto out = LayoutRoom(room, priors_, options_, 3);
  ASSERT_TRUE(out.ok()) << out.status();
  const scene::RoomLayout& l = out->layout;
  EXPECT_FALSE(l.objects[0].placed);
  EXPECT_TRUE(l.objects[1].placed);
  EXPECT_TRUE(l.objects[2].placed);
  EXPECT_EQ(l.stats.objects_discarded, 1);
  EXPECT_EQ(l.stats.objects_alone, 2);
  ExpectClean(room, l, 3);
}

TEST_F(FittingTest, AGroupWithNoWideEnoughSpanFailsAtOnce) {
  priors_.AddModel(MakeModel("counter", "kitchen_cabinet", {2.5, 0.9, 0.6}));
  scene::Room room = RectRoom("narrow", 2.0, 2.0);
  room.objects = {MakeObject("c", "counter")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->layout.objects[0].placed);
  // Only the corner and flush heuristics: two per wall, in each of the two passes (keeping a
  // passage to other groups, then not).
  EXPECT_LE(out->layout.stats.poses_tried, 16);
}

TEST_F(FittingTest, ATvStandCountsInItsGroupsFootprint) {
  // The TV stand's tier comes from the category table (floor furniture, although its category
  // begins with "tv"); it stands 2.4 m in front of the sofa, the TV on it.
  priors_.AddModel(MakeModel("sofa", "sofa", {2.0, 0.85, 0.9}, scene::Tier::kFloor, true));
  priors_.AddModel(
      MakeModel("stand", "tv_stand", {1.6, 0.5, 0.45}, scene::DefaultTierForCategory("tv_stand")));
  priors_.AddModel(MakeModel("tv", "tv", {1.2, 0.7, 0.1}, scene::DefaultTierForCategory("tv")));
  priors_.AddModel(MakeModel("wardrobe", "wardrobe", {1.5, 2.0, 0.6}));
  priors_.AddPairwise("sofa", "stand", {{0, 0, 2.4, kPi}});
  priors_.AddPairwise("sofa", "tv", {{0, 0.5, 2.45, kPi}});
  ASSERT_EQ(scene::DefaultTierForCategory("tv_stand"), scene::Tier::kFloor);
  scene::Room room = RectRoom("living", 4.0, 3.6);
  room.openings = {Door("d", 1.2, -0.05, 2.1, 0.05)};
  room.objects = {MakeObject("s", "sofa"), MakeObject("st", "stand"), MakeObject("t", "tv"),
                  MakeObject("w", "wardrobe")};
  options_.hyper = HyperMode::kFallback;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ASSERT_EQ(l.objects.size(), room.objects.size());
    EXPECT_EQ(l.objects[1].parent_id, "s");
    ExpectClean(room, l, seed);
  }
}

TEST_F(FittingTest, APendantLampKeepsItsHeightAndTakesNoFloorSpace) {
  ASSERT_EQ(scene::DefaultTierForCategory("Lighting"), scene::Tier::kCeiling);
  priors_.AddModel(
      MakeModel("pendant", "Lighting", {1.6, 0.7, 0.3}, scene::DefaultTierForCategory("Lighting")));
  scene::Room room = RectRoom("r", 2.2, 2.25);
  room.objects = {MakeObject("b", "bed"), MakeObject("n1", "nightstand"),
                  MakeObject("p", "pendant")};
  room.objects[2].transform = {1.1, 2.1, 1.1, 0.3};
  auto out = LayoutRoom(room, priors_, options_, 5);
  ASSERT_TRUE(out.ok()) << out.status();
  const scene::RoomLayout& l = out->layout;
  ASSERT_TRUE(l.objects[2].placed);
  EXPECT_EQ(l.objects[2].transform, room.objects[2].transform);
  // The bed and its nightstand still fit: the lamp above them takes no floor space.
  EXPECT_TRUE(l.objects[0].placed);
  EXPECT_TRUE(l.objects[1].placed);
}

// A model list without poses gives ceiling objects at floor level: they hang from the ceiling,
// inside the room, clear of each other and of anything tall enough to reach them.
TEST_F(FittingTest, CeilingObjectsGivenAtFloorLevelHangFromTheCeilingInsideTheRoom) {
  priors_.AddModel(MakeModel("chandelier", "chandelier", {1.0, 0.8, 1.0},
                             scene::DefaultTierForCategory("chandelier")));
  priors_.AddModel(MakeModel("shelf", "bookshelf", {0.9, 2.5, 0.4}));  // tall: reaches 2.5 m
  scene::Room room = RectRoom("r", 4.0, 3.0);
  room.height = 3.0;
  room.objects = {MakeObject("b", "bed"),         MakeObject("n1", "nightstand"),
                  MakeObject("s", "shelf"),       MakeObject("c1", "chandelier"),
                  MakeObject("c2", "chandelier"), MakeObject("c3", "chandelier")};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    for (size_t i = 3; i < 6; ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " object " << i;
      // Its top at the ceiling.
      EXPECT_NEAR(l.objects[i].transform.y + 0.8, room.height, 1e-9) << "seed " << seed;
      const geometry::Obb fi = LaidOutFootprint(room, l, i);
      EXPECT_TRUE(geometry::Contains(room.shape, fi, 1e-6)) << "seed " << seed << " object " << i;
      for (size_t j = 2; j < i; ++j) {  // the shelf and the lamps before it reach its height
        if (!l.objects[j].placed) continue;
        EXPECT_FALSE(geometry::Overlaps(fi, LaidOutFootprint(room, l, j)))
            << "seed " << seed << " objects " << j << ", " << i;
      }
    }
    // The first lamp hangs in the middle of the room.
    const geometry::Obb first = LaidOutFootprint(room, l, 3);
    EXPECT_NEAR(first.center.x, 2.0, 1e-9) << "seed " << seed;
    EXPECT_NEAR(first.center.z, 1.5, 1e-9) << "seed " << seed;
  }
}

// A ceiling object that cannot hang anywhere inside the room is not placed, and counted.
TEST_F(FittingTest, ACeilingObjectWiderThanTheRoomIsNotPlaced) {
  priors_.AddModel(MakeModel("wide", "chandelier", {5.0, 0.5, 0.5}, scene::Tier::kCeiling));
  scene::Room room = RectRoom("r", 4.0, 3.0);
  room.objects = {MakeObject("w", "wide")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->layout.objects[0].placed);
  EXPECT_EQ(out->layout.stats.objects_discarded, 1);
}

// Distance of `box` to the nearest edge of a w x d rectangle room, and how many edges it touches.
int WallsTouched(const geometry::Obb& box, double w, double d, double tolerance = 1e-3) {
  const geometry::Aabb2 b = box.Bounds();
  return (b.min.x < tolerance) + (b.min.z < tolerance) + (b.max.x > w - tolerance) +
         (b.max.z > d - tolerance);
}

// Kitchen counters stand in a run: each beside the one before it, along the wall and round the
// corner (paper section 6 names runs along walls as the method's weak point).
TEST_F(FittingTest, KitchenCountersStandInARunThatTurnsTheCorner) {
  priors_.AddModel(MakeModel("counter", "kitchen_cabinet", {1.0, 0.9, 0.6}));
  scene::Room room = RectRoom("k", 3.2, 2.6);
  room.objects = {MakeObject("c1", "counter"), MakeObject("c2", "counter"),
                  MakeObject("c3", "counter"), MakeObject("c4", "counter")};
  int turned = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ExpectClean(room, l, seed);
    for (size_t i = 0; i < 4; ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " counter " << i;
      EXPECT_GE(WallsTouched(LaidOutFootprint(room, l, i), 3.2, 2.6), 1) << "seed " << seed;
    }
    // Each counter stands beside one before it (within the run's gap, 1.5 x group_gap_m): the
    // run is connected.
    bool turns = false;
    for (size_t i = 1; i < 4; ++i) {
      const geometry::Obb b = LaidOutFootprint(room, l, i);
      bool beside = false;
      for (size_t j = 0; j < i; ++j) {
        beside = beside || geometry::Overlaps(LaidOutFootprint(room, l, j), b,
                                              1.5 * options_.group_gap_m + 1e-3);
        turns = turns || std::abs(geometry::WrapAngle(l.objects[i].transform.theta -
                                                      l.objects[j].transform.theta)) > 0.1;
      }
      EXPECT_TRUE(beside) << "seed " << seed << " counter " << i;
    }
    turned += turns ? 1 : 0;
  }
  // Four 1 m counters never fit one 3.2 m wall with their gaps: a connected run turns a corner.
  EXPECT_EQ(turned, 20);
}

TEST_F(FittingTest, HungCabinetsStandInARun) {
  priors_.AddModel(MakeModel("upper", "hanging_kitchen_cabinet", {0.8, 0.7, 0.35},
                             scene::DefaultTierForCategory("hanging_kitchen_cabinet")));
  scene::Room room = RectRoom("k", 3.0, 2.4);
  room.objects = {MakeObject("u1", "upper"), MakeObject("u2", "upper"), MakeObject("u3", "upper"),
                  MakeObject("u4", "upper"), MakeObject("u5", "upper")};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    for (size_t i = 1; i < room.objects.size(); ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed << " cabinet " << i;
      const geometry::Obb b = LaidOutFootprint(room, l, i);
      bool beside = false;
      for (size_t j = 0; j < i; ++j) {
        const geometry::Obb a = LaidOutFootprint(room, l, j);
        beside = beside || geometry::Overlaps(a, b, 0.05);
        EXPECT_FALSE(geometry::Overlaps(a, b)) << "seed " << seed << " cabinets " << j << ", " << i;
      }
      EXPECT_TRUE(beside) << "seed " << seed << " cabinet " << i;
    }
  }
}

// Where the room allows it, groups keep a passage between them (LayoutOptions::passage_m) rather
// than standing 2 cm apart: side by side they would wall the floor in two.
TEST_F(FittingTest, GroupsKeepAPassageBetweenThemWhereTheRoomAllowsIt) {
  priors_.AddModel(MakeModel("dresser", "dresser", {1.6, 0.9, 0.5}));
  priors_.AddModel(MakeModel("desk", "desk", {1.2, 0.75, 0.6}));
  priors_.AddModel(MakeModel("armchair", "armchair", {0.8, 0.9, 0.8}));
  scene::Room room = RectRoom("r", 4.0, 3.0);
  room.objects = {MakeObject("d", "dresser"), MakeObject("k", "desk"), MakeObject("a", "armchair")};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    for (size_t i = 0; i < 3; ++i) {
      ASSERT_TRUE(l.objects[i].placed) << "seed " << seed;
      for (size_t j = 0; j < i; ++j) {
        EXPECT_FALSE(geometry::Overlaps(LaidOutFootprint(room, l, i), LaidOutFootprint(room, l, j),
                                        options_.passage_m - 1e-3))
            << "seed " << seed << " objects " << j << ", " << i;
      }
    }
  }
}

// A group alone in a room stands in a corner, against two walls.
TEST_F(FittingTest, AGroupAloneStandsInACorner) {
  priors_.AddModel(MakeModel("wardrobe", "wardrobe", {1.6, 2.2, 0.6}));
  scene::Room room = RectRoom("r", 4.0, 3.5);
  room.objects = {MakeObject("w", "wardrobe")};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    ASSERT_TRUE(out->layout.objects[0].placed);
    EXPECT_EQ(WallsTouched(LaidOutFootprint(room, out->layout, 0), 4.0, 3.5), 2) << "seed " << seed;
  }
}

TEST_F(FittingTest, WithoutWallPriorsTheChairsOfADeskFaceTheRoom) {
  // The chair sits at the desk's -Z (its back, where the arranger puts the wall): the group
  // turns so that the chair is between the desk and the room, not between the desk and the wall.
  priors_.AddModel(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
  priors_.AddModel(MakeModel("chair", "office_chair", {0.6, 1.0, 0.6}));
  priors_.AddPairwise("desk", "chair", {{0, 0, -0.65, kPi}});
  scene::Room room = RectRoom("study", 4, 3.5);
  room.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  auto wall_distance = [&](geometry::Vec2 p) {
    double nearest = 1e9;
    for (size_t e = 0; e < room.shape.size(); ++e) {
      nearest = std::min(
          nearest, geometry::DistanceToSegment(p, room.shape.EdgeStart(e), room.shape.EdgeEnd(e)));
    }
    return nearest;
  };
  for (uint64_t seed = 0; seed < 20; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ASSERT_TRUE(l.objects[0].placed && l.objects[1].placed);
    const geometry::Obb desk = LaidOutFootprint(room, l, 0);
    const geometry::Obb chair = LaidOutFootprint(room, l, 1);
    EXPECT_GT(wall_distance(chair.center), wall_distance(desk.center)) << "seed " << seed;
    EXPECT_LT(wall_distance(desk.center), 0.31) << "seed " << seed;  // its back on the wall
  }
}

TEST_F(FittingTest, AMemberTheGroupsPriorsPutIntoAnotherStandsOnItsOwn) {
  // The wardrobe's only prior puts it half into the bed: no draw avoids that, so it leaves the
  // group and is arranged as a group of its own.
  priors_.AddModel(MakeModel("wardrobe", "wardrobe", {1.0, 2.0, 0.6}));
  priors_.AddPairwise("bed", "wardrobe", {{0.6, 0, 0, 0}});
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("b", "bed"), MakeObject("w", "wardrobe")};
  for (uint64_t seed = 0; seed < 10; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ASSERT_TRUE(l.objects[0].placed && l.objects[1].placed);
    EXPECT_NE(l.objects[0].group_id, l.objects[1].group_id);
    EXPECT_EQ(l.stats.objects_alone, 1);
    EXPECT_EQ(l.stats.groups_degraded, 1);
    EXPECT_FALSE(geometry::Overlaps(LaidOutFootprint(room, l, 0), LaidOutFootprint(room, l, 1)));
  }
}

// A surface object its priors put onto another on the same support moves to a free spot of that
// support's top: it stays in its group, on the desk, instead of standing alone on the floor.
TEST_F(FittingTest, ASurfaceObjectThatCollidesOnItsSupportMovesToAFreeSpotOfIt) {
  priors_.AddModel(MakeModel("desk", "desk", {1.6, 0.75, 0.66}, scene::Tier::kFloor, true));
  priors_.AddModel(MakeModel("computer", "computer", {0.65, 0.5, 0.36}, scene::Tier::kSurface));
  priors_.AddModel(MakeModel("laptop", "laptop", {0.32, 0.03, 0.23}, scene::Tier::kSurface));
  // Both drawn at the desk's centre, on its top.
  priors_.AddPairwise("desk", "computer", {{0, 0.75, 0, 0}});
  priors_.AddPairwise("desk", "laptop", {{0.1, 0.75, 0.05, 0}});
  scene::Room room = RectRoom("r", 4, 3);
  room.objects = {MakeObject("d", "desk"), MakeObject("c", "computer"), MakeObject("l", "laptop")};
  options_.hyper = HyperMode::kFallback;  // pairwise draws: no hyper-relation for the pair
  for (uint64_t seed = 0; seed < 10; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const scene::RoomLayout& l = out->layout;
    ASSERT_EQ(l.objects.size(), 3u);
    ASSERT_TRUE(l.objects[0].placed && l.objects[1].placed && l.objects[2].placed);
    EXPECT_EQ(l.objects[2].group_id, l.objects[0].group_id) << "seed " << seed;
    EXPECT_EQ(l.stats.objects_alone, 0) << "seed " << seed;
    EXPECT_NEAR(l.objects[2].transform.y, 0.75, 1e-9) << "seed " << seed;
    const geometry::Obb desk = LaidOutFootprint(room, l, 0);
    const geometry::Obb laptop = LaidOutFootprint(room, l, 2);
    for (const geometry::Vec2& corner : laptop.Corners())
      EXPECT_TRUE(geometry::Contains(desk, corner + (desk.center - corner) * 1e-9))
          << "seed " << seed;
    EXPECT_LE(geometry::OverlapArea(laptop, LaidOutFootprint(room, l, 1)), 1e-3) << "seed " << seed;
  }
}

TEST(OpenSideTurnTest, TheSideWithoutSecondariesGoesToTheWall) {
  const geometry::Aabb2 root{{-0.6, -0.3}, {0.6, 0.3}};
  const geometry::Obb front{{0, 0.7}, {0.3, 0.3}, 0};
  const geometry::Obb back{{0, -0.7}, {0.3, 0.3}, 0};
  const geometry::Obb side{{1.0, -0.2}, {0.2, 0.2}, 0};
  EXPECT_EQ(OpenSideTurn(root, {}), 0);
  EXPECT_EQ(OpenSideTurn(root, {front, side}), 0);
  EXPECT_EQ(OpenSideTurn(root, {back}), kPi);
  // Chairs on both long sides: the group's end goes against the wall.
  EXPECT_EQ(std::abs(OpenSideTurn(root, {front, back})), kPi / 2);
}

TEST(UnionAreaTest, OverlapsCountOnce) {
  GroupShape s;
  s.boxes = {{geometry::Obb{{0, 0}, {1, 1}, 0}, 1}, {geometry::Obb{{1, 0}, {1, 1}, 0}, 1}};
  ComputeUnionArea(s);
  EXPECT_NEAR(s.area, 6, 1e-9);
}

}  // namespace
}  // namespace hl::layout
