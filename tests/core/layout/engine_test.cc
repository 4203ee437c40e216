// In-group sampling and bad input, through LayoutRoom.
#include "core/layout/engine.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/testing/fake_priors.h"
#include "tests/testing/scene_builders.h"

namespace hl::layout {
namespace {

using ::hl::testing::FakePriors;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using ::testing::HasSubstr;

constexpr double kPi = geometry::kPi;

bool SamePose(const scene::Transform& a, const scene::Transform& b) {
  return std::abs(a.x - b.x) < 1e-9 && std::abs(a.y - b.y) < 1e-9 && std::abs(a.z - b.z) < 1e-9 &&
         std::abs(geometry::WrapAngle(a.theta - b.theta)) < 1e-9;
}

class EngineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.min_coherence = 0;  // the hand-made priors hold one pose per spot
    priors_.AddModel(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
    priors_.AddModel(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
    priors_.AddModel(MakeModel("lamp", "lamp", {0.2, 0.4, 0.2}, scene::Tier::kSurface));
    priors_.AddModel(MakeModel("table", "table", {1.6, 0.75, 0.9}, scene::Tier::kFloor, true));
    priors_.AddPairwise("desk", "chair", {{0.1, 0, 0.6, kPi}, {-0.2, 0, 0.55, kPi}});
    priors_.AddPairwise("desk", "lamp", {{-0.45, 0.75, -0.1, 0}, {0.45, 0.75, -0.1, 0}});
    // Six seats around a table; two chains.
    priors_.AddPairwise("table", "chair",
                        {{-0.4, 0, 0.7, kPi},
                         {0.4, 0, 0.7, kPi},
                         {-0.4, 0, -0.7, 0},
                         {0.4, 0, -0.7, 0},
                         {-1.1, 0, 0, kPi / 2},
                         {1.1, 0, 0, -kPi / 2}});
    priors_.AddChains("table", "chair", {{0, 1, 2, 3, 4, 5}, {5, 4, 3, 2}});
  }

  scene::Transform Rel(const scene::RoomLayout& l, int parent, int child) const {
    return scene::Relative(l.objects[parent].transform, l.objects[child].transform);
  }

  FakePriors priors_;
  LayoutOptions options_;
};

TEST_F(EngineTest, OneChildTakesOnePairwisePrior) {
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  for (uint64_t seed = 0; seed < 8; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    const auto& l = out->layout;
    ASSERT_TRUE(l.objects[0].placed && l.objects[1].placed);
    EXPECT_EQ(l.objects[1].parent_id, "d");
    EXPECT_EQ(l.objects[0].group_id, l.objects[1].group_id);
    const scene::Transform rel = Rel(l, 0, 1);
    EXPECT_TRUE(SamePose(rel, {0.1, 0, 0.6, kPi}) || SamePose(rel, {-0.2, 0, 0.55, kPi}));
  }
}

TEST_F(EngineTest, RelativePositionScalesWithTheParent) {
  scene::Room room = RectRoom("r", 6, 6);
  room.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  room.objects[0].scale = {2, 1, 2};
  auto out = LayoutRoom(room, priors_, options_, 3);
  ASSERT_TRUE(out.ok()) << out.status();
  const scene::Transform rel = Rel(out->layout, 0, 1);
  EXPECT_TRUE(SamePose(rel, {0.2, 0, 1.2, kPi}) || SamePose(rel, {-0.4, 0, 1.1, kPi}));
}

TEST_F(EngineTest, CopiesFollowTheFirstEntriesOfAPatternChain) {
  scene::Room room = RectRoom("r", 5, 5);
  room.objects = {MakeObject("t", "table"), MakeObject("c1", "chair"), MakeObject("c2", "chair"),
                  MakeObject("c3", "chair"), MakeObject("c4", "chair")};
  const auto poses = priors_.GetPairwise("table", "chair").value()->poses;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    auto out = LayoutRoom(room, priors_, options_, seed);
    ASSERT_TRUE(out.ok()) << out.status();
    std::vector<int> used;
    for (int c = 1; c <= 4; ++c) {
      const scene::Transform rel = Rel(out->layout, 0, c);
      int index = -1;
      for (size_t k = 0; k < poses.size(); ++k) {
        if (SamePose(rel, poses[k])) index = static_cast<int>(k);
      }
      used.push_back(index);
    }
    EXPECT_TRUE(used == (std::vector<int>{0, 1, 2, 3}) || used == (std::vector<int>{5, 4, 3, 2}))
        << "seed " << seed;
  }
}

TEST_F(EngineTest, DistinctChildrenUseTheHyperRelation) {
  priors::HyperRelation h;
  h.key = priors::HyperKey::Make("desk", {"lamp", "chair"});
  h.priors = {{1, 0}};  // key order: chair, lamp
  priors_.AddHyper(h);
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("d", "desk"), MakeObject("l", "lamp"), MakeObject("c", "chair")};
  auto out = LayoutRoom(room, priors_, options_, 9);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->layout.stats.hyper_used, 1);
  EXPECT_TRUE(SamePose(Rel(out->layout, 0, 2), {-0.2, 0, 0.55, kPi}));
  EXPECT_TRUE(SamePose(Rel(out->layout, 0, 1), {-0.45, 0.75, -0.1, 0}));
  EXPECT_NEAR(out->layout.objects[1].transform.y, 0.75, 1e-12);  // on the desk
}

TEST_F(EngineTest, MissingHyperRelationIsReportedInWaitMode) {
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("d", "desk"), MakeObject("l", "lamp"), MakeObject("c", "chair")};
  auto out = LayoutRoom(room, priors_, options_, 9);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->missing_hyper.size(), 1u);
  EXPECT_EQ(out->missing_hyper[0].Encode(), "desk|chair,lamp");
  EXPECT_EQ(out->layout.stats.hyper_missing, 1);
  EXPECT_TRUE(out->layout.objects.empty());
}

TEST_F(EngineTest, FallbackSamplesPairwiseAndSaysSo) {
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("d", "desk"), MakeObject("l", "lamp"), MakeObject("c", "chair")};
  options_.hyper = HyperMode::kFallback;
  auto out = LayoutRoom(room, priors_, options_, 9);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_TRUE(out->missing_hyper.empty());
  EXPECT_EQ(out->layout.stats.hyper_fallback, 1);
  for (const auto& o : out->layout.objects) EXPECT_TRUE(o.placed);
}

TEST_F(EngineTest, OffModeNeverReadsHyperRelations) {
  scene::Room room = RectRoom("r", 4, 4);
  room.objects = {MakeObject("d", "desk"), MakeObject("l", "lamp"), MakeObject("c", "chair")};
  options_.hyper = HyperMode::kOff;
  auto out = LayoutRoom(room, priors_, options_, 9);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(priors_.hyper_reads(), 0);
  EXPECT_EQ(out->layout.stats.hyper_used + out->layout.stats.hyper_fallback, 0);
}

TEST_F(EngineTest, RoomWithoutFurnitureIsAnEmptyLayout) {
  const scene::Room room = RectRoom("empty", 3, 3);
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_TRUE(out->layout.objects.empty());
  EXPECT_EQ(out->layout.stats.crowding, 0);
  EXPECT_EQ(out->layout.room_id, "empty");
}

TEST_F(EngineTest, SelfCrossingPolygonIsInvalidArgument) {
  scene::Room room;
  room.id = "bowtie";
  room.shape = geometry::Polygon({{0, 0}, {3, 3}, {3, 0}, {0, 3}});
  room.objects = {MakeObject("d", "desk")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(out.status().message()), HasSubstr("bowtie"));
}

TEST_F(EngineTest, NanIsInvalidArgument) {
  scene::Room room = RectRoom("nan", 3, 3);
  room.objects = {MakeObject("d", "desk")};
  room.objects[0].transform.x = std::nan("");
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(out.status().message()), HasSubstr("objects[0]"));
}

TEST_F(EngineTest, ObjectLargerThanTheRoomIsInvalidArgument) {
  priors_.AddModel(MakeModel("huge", "wardrobe", {5, 2, 5}));
  scene::Room room = RectRoom("small", 2, 2);
  room.objects = {MakeObject("h", "huge")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(out.status().message()), HasSubstr("larger than the room"));
}

TEST_F(EngineTest, UnknownModelWithoutBoxIsInvalidArgument) {
  scene::Room room = RectRoom("r", 3, 3);
  room.objects = {MakeObject("x", "nowhere")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(std::string(out.status().message()), HasSubstr("nowhere"));
}

TEST_F(EngineTest, UnknownModelUsesTheObjectsOwnBox) {
  scene::Room room = RectRoom("r", 3, 3);
  room.objects = {MakeObject("x", "nowhere")};
  room.objects[0].local_bbox = scene::Aabb3{{-0.3, 0, -0.2}, {0.3, 1, 0.2}};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_TRUE(out->layout.objects[0].placed);
  EXPECT_EQ(out->layout.objects[0].local_bbox, *room.objects[0].local_bbox);
}

TEST_F(EngineTest, TwoCopiesOfASelfRelatedModelAreTwoGroups) {
  priors_.AddPairwise("table", "table", {{0, 0, 1.2, 0}});
  scene::Room room = RectRoom("r", 5, 5);
  room.objects = {MakeObject("t1", "table"), MakeObject("t2", "table")};
  auto out = LayoutRoom(room, priors_, options_, 4);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->layout.stats.groups, 2);
  EXPECT_NE(out->layout.objects[0].group_id, out->layout.objects[1].group_id);
  EXPECT_TRUE(out->layout.objects[0].placed && out->layout.objects[1].placed);
}

TEST_F(EngineTest, IncoherentPriorsDoNotGroup) {
  // Desk -> chair with poses scattered over the room: no coherent relation, two groups.
  std::vector<scene::Transform> scattered;
  scattered.reserve(20);
  for (int i = 0; i < 20; ++i)
    scattered.push_back({-2.0 + 0.37 * i, 0, 1.0 + 0.29 * (i % 7), 0.4 * i});
  priors_.AddPairwise("desk", "chair", scattered);
  options_.min_coherence = 0.5;
  scene::Room room = RectRoom("r", 5, 5);
  room.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  auto out = LayoutRoom(room, priors_, options_, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_EQ(out->layout.stats.groups, 2);
  EXPECT_TRUE(out->layout.objects[1].parent_id.empty());
}

TEST_F(EngineTest, CrowdingIsFootprintOverFloorArea) {
  scene::Room room = RectRoom("r", 4, 3);
  room.objects = {MakeObject("t", "table")};
  auto out = LayoutRoom(room, priors_, options_, 4);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_NEAR(out->layout.stats.crowding, 1.6 * 0.9 / 12, 1e-12);
}

}  // namespace
}  // namespace hl::layout

namespace hl::layout {
namespace {

// Options from a peer (a worker's task) are checked by the engine itself: a density level whose
// 2^level poses per metre cannot be counted, or a distance that is not a number, is an error, not
// a loop without end.
TEST(EngineBoundsTest, OptionsOutsideTheirBoundsAreRefused) {
  testing::FakePriors priors;
  priors.AddModel(testing::MakeModel("desk", "desk", {1.2, 0.75, 0.6}));
  scene::Room room = testing::RectRoom("r", 4, 4);
  room.objects = {testing::MakeObject("d", "desk")};
  LayoutOptions ok;
  EXPECT_TRUE(ValidateLayoutOptions(ok).ok());
  auto refused = [&](LayoutOptions options, const std::string& field) {
    SCOPED_TRACE(field);
    EXPECT_THAT(std::string(ValidateLayoutOptions(options).message()), ::testing::HasSubstr(field));
    absl::StatusOr<LayoutOutcome> out = LayoutRoom(room, priors, options, 1);
    EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  };
  LayoutOptions dense;
  dense.max_density_level = kMaxDensityLevel + 1;
  refused(dense, "max_density_level");
  dense.max_density_level = -1;
  refused(dense, "max_density_level");
  LayoutOptions nan_gap;
  nan_gap.group_gap_m = std::nan("");
  refused(nan_gap, "group_gap_m");
  LayoutOptions far_door;
  far_door.door_clearance_m = 1e9;
  refused(far_door, "door_clearance_m");
  LayoutOptions poses;
  poses.max_random_poses = -5;
  refused(poses, "max_random_poses");
  LayoutOptions room_poses;
  room_poses.max_poses_per_room = -1;
  refused(room_poses, "max_poses_per_room");
}

// A room a kilometre across is refused by validation, naming the field.
TEST(EngineBoundsTest, RoomsPastTheExtentLimitAreRefused) {
  testing::FakePriors priors;
  scene::Room room = testing::RectRoom("long", 2 * scene::kMaxRoomExtentM, 0.5);
  absl::StatusOr<LayoutOutcome> out = LayoutRoom(room, priors, LayoutOptions(), 1);
  EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(out.status().message()), ::testing::HasSubstr("roomShape"));
  EXPECT_THAT(std::string(out.status().message()), ::testing::HasSubstr("exceeds the limit"));
}

// Object ids and model ids past kMaxIdBytes are refused, naming the object and field: the prior
// lookups build a key of two model ids for each pair of objects.
TEST(EngineBoundsTest, IdsPastTheLimitAreRefused) {
  testing::FakePriors priors;
  const std::string longest(scene::kMaxIdBytes, 'm');
  scene::Room room = testing::RectRoom("ids", 4, 4);
  room.objects.push_back(testing::MakeObject("a", longest, 1, 1));
  room.objects.push_back(testing::MakeObject(longest, "chair", 2, 2));
  EXPECT_TRUE(scene::ValidateRoom(room).ok()) << "ids of exactly the limit pass";
  for (const bool model : {true, false}) {
    scene::Room bad = room;
    (model ? bad.objects[0].model_id : bad.objects[1].id) += "x";
    absl::StatusOr<LayoutOutcome> out = LayoutRoom(bad, priors, LayoutOptions(), 1);
    EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(out.status().message()),
                ::testing::HasSubstr(model ? "objects[0].modelId: 257 bytes exceeds the limit"
                                           : "objects[1].id: 257 bytes exceeds the limit"));
  }
}

// The poses tried for objects that fit nowhere stay bounded in the largest room allowed at the
// densest level: a long corridor too narrow for its picture and its desk. Without the bounds the
// densest level alone would make 2^16 poses per metre of 2 km of wall (over 10^8).
TEST(EngineBoundsTest, PosesTriedStayBoundedInTheLargestRoomAtTheDensestLevel) {
  testing::FakePriors priors;
  priors.AddModel(testing::MakeModel("picture", "picture", {1.0, 0.6, 0.04}, scene::Tier::kWall));
  priors.AddModel(testing::MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor));
  // 2 cm deep: the picture (4 cm) and the desk (60 cm) fit on no wall and nowhere on the floor.
  scene::Room room = testing::RectRoom("corridor", scene::kMaxRoomExtentM - 1, 0.02);
  room.objects = {testing::MakeObject("p", "picture"), testing::MakeObject("d", "desk")};
  LayoutOptions options;
  options.max_density_level = kMaxDensityLevel;
  absl::StatusOr<LayoutOutcome> out = LayoutRoom(room, priors, options, 1);
  ASSERT_TRUE(out.ok()) << out.status();
  std::printf("poses tried: %lld\n", static_cast<long long>(out->layout.stats.poses_tried));
  EXPECT_LT(out->layout.stats.poses_tried, int64_t{2} << 20);
  for (const scene::ObjectLayout& o : out->layout.objects) EXPECT_FALSE(o.placed) << o.object_id;
}

// What a client can make one room cost is bounded: hundreds of objects in a polygon of a thousand
// walls, each 2.5 cm long (a zigzag round a circle), try about 2 million poses without the bound
// (seconds of one core). With it the room stops at max_poses_per_room, the objects still to place
// stay unplaced, and the layout is as deterministic as any.
TEST(EngineBoundsTest, PosesPerRoomAreBoundedInARoomOfManyShortWallsAndManyObjects) {
  testing::FakePriors priors;
  priors.AddModel(testing::MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
  priors.AddModel(testing::MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
  priors.AddModel(testing::MakeModel("shelf", "shelf", {1.0, 2.0, 0.4}));
  priors.AddModel(testing::MakeModel("picture", "picture", {0.8, 0.6, 0.04}, scene::Tier::kWall));
  priors.AddPairwise("desk", "chair", {{0.1, 0, 0.6, geometry::kPi}});
  std::vector<geometry::Vec2> zigzag;
  constexpr int kVertices = 1000;  // a submitted room's limit (RoomLimits::max_vertices)
  for (int i = 0; i < kVertices; ++i) {
    const double a = 2 * geometry::kPi * i / kVertices, r = i % 2 == 0 ? 4.0 : 3.9;
    zigzag.push_back({5 + r * std::cos(a), 5 + r * std::sin(a)});
  }
  scene::Room room;
  room.id = "zigzag";
  room.shape = geometry::Polygon(zigzag);
  const char* models[] = {"desk", "chair", "shelf", "picture"};
  for (int i = 0; i < 400; ++i) {
    room.objects.push_back(testing::MakeObject("o" + std::to_string(i), models[i % 4]));
  }
  ASSERT_TRUE(scene::ValidateRoom(room).ok()) << scene::ValidateRoom(room);
  LayoutOptions options;
  options.min_coherence = 0;
  absl::StatusOr<LayoutOutcome> out = LayoutRoom(room, priors, options, 7);
  ASSERT_TRUE(out.ok()) << out.status();
  const scene::LayoutStats& stats = out->layout.stats;
  EXPECT_EQ(stats.poses_tried, options.max_poses_per_room);
  EXPECT_GT(stats.objects_discarded, 0);
  absl::StatusOr<LayoutOutcome> again = LayoutRoom(room, priors, options, 7);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->layout.objects.size(), out->layout.objects.size());
  for (size_t i = 0; i < out->layout.objects.size(); ++i) {
    EXPECT_EQ(again->layout.objects[i].placed, out->layout.objects[i].placed) << i;
    EXPECT_TRUE(SamePose(again->layout.objects[i].transform, out->layout.objects[i].transform));
  }
  // A smaller bound stops earlier; a room that needs fewer poses is not touched by it.
  options.max_poses_per_room = 500;
  absl::StatusOr<LayoutOutcome> small = LayoutRoom(room, priors, options, 7);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(small->layout.stats.poses_tried, 500);
  scene::Room study = testing::RectRoom("study", 4, 4);
  study.objects = {testing::MakeObject("d", "desk"), testing::MakeObject("c", "chair")};
  absl::StatusOr<LayoutOutcome> easy = LayoutRoom(study, priors, options, 7);
  ASSERT_TRUE(easy.ok());
  EXPECT_LT(easy->layout.stats.poses_tried, 500);
  for (const scene::ObjectLayout& o : easy->layout.objects) EXPECT_TRUE(o.placed) << o.object_id;
}

}  // namespace
}  // namespace hl::layout
