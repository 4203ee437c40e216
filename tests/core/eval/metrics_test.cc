#include "core/eval/metrics.h"

#include <gtest/gtest.h>

#include "tests/testing/scene_builders.h"

namespace hl::eval {
namespace {

using ::hl::testing::Door;
using ::hl::testing::MakeModel;
using ::hl::testing::RectRoom;
using ::hl::testing::Window;

class MetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    catalog_.Add(MakeModel("box", "cabinet", {1.0, 1.0, 1.0}));
    catalog_.Add(MakeModel("tall", "wardrobe", {1.0, 2.0, 0.6}));
    catalog_.Add(MakeModel("low", "bench", {1.0, 0.4, 0.4}));
    catalog_.Add(MakeModel("desk", "desk", {1.2, 0.75, 0.6}));
    catalog_.Add(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
    catalog_.Add(MakeModel("wall", "divider", {0.1, 2.0, 4.0}));
    room_ = RectRoom("r", 4, 4);
  }
  // Places model `model` at (x, z) turned by theta, in group `group` with parent `parent`.
  void Put(const std::string& model, double x, double z, int group, const std::string& parent = "",
           double theta = 0) {
    scene::Object o;
    o.id = "o" + std::to_string(room_.objects.size());
    o.model_id = model;
    o.local_bbox = catalog_.Find(model)->bbox;  // as an SK input carries them
    o.category = catalog_.Find(model)->category;
    room_.objects.push_back(o);
    scene::ObjectLayout ol;
    ol.object_id = o.id;
    ol.transform = {x, 0, z, theta};
    ol.placed = true;
    ol.group_id = group;
    ol.parent_id = parent;
    ol.local_bbox = catalog_.Find(model)->bbox;
    layout_.objects.push_back(ol);
  }
  RoomMetrics Eval() const { return EvaluateRoom(room_, layout_, &catalog_); }

  scene::ModelCatalog catalog_;
  scene::Room room_;
  scene::RoomLayout layout_;
};

TEST_F(MetricsTest, ObjectHalfOutsideIsOutOfBoundsWithinTolerance) {
  Put("box", 0.5, 2, 0);     // touching the wall: inside
  Put("box", 0.49, 0.8, 1);  // 1 cm over the wall: within the 2 cm tolerance
  Put("box", 3.9, 3, 2);     // 0.4 m outside
  const RoomMetrics m = Eval();
  EXPECT_EQ(m.placed, 3);
  EXPECT_EQ(m.oob, 1);
}

TEST_F(MetricsTest, CollisionsAreSplitByKind) {
  Put("box", 1, 1, 0);
  Put("box", 1.5, 1.2, 1);  // overlaps object 0: between groups
  Put("box", 3, 3, 2);
  Put("low", 3.2, 2.9, 2, "o2");  // child of o2 overlapping it: parent-child
  Put("low", 3.3, 3.1, 2, "o2");  // sibling of o3, overlapping it
  const RoomMetrics m = Eval();
  EXPECT_EQ(m.col_between_groups, 1);
  EXPECT_EQ(m.col_parent_child, 2);  // o3 and o4 both overlap their parent o2
  EXPECT_EQ(m.col_siblings, 1);
  EXPECT_EQ(m.col_objects, 5);
  const TotalMetrics t = Summarize(std::vector<RoomMetrics>{m});
  EXPECT_DOUBLE_EQ(t.col_scene, 1.0);
  EXPECT_DOUBLE_EQ(t.col_obj, 1.0);
  EXPECT_EQ(t.sibling_collisions, 1);
}

TEST_F(MetricsTest, SeatTuckedUnderItsDeskIsNoCollision) {
  Put("desk", 2, 0.3, 0);
  Put("chair", 2, 0.6, 0, "o0", geometry::kPi);
  const RoomMetrics m = Eval();
  EXPECT_EQ(m.col_objects, 0);
}

// Inputs that carry their boxes and categories score the same without the catalog: the
// category gives the tier (a ceiling lamp is no furniture) and seats (tucked under the desk).
TEST_F(MetricsTest, InputsWithBoxesAndCategoriesScoreTheSameWithoutTheCatalog) {
  catalog_.Add(MakeModel("lamp", "chandelier", {0.8, 0.6, 0.8}, scene::Tier::kCeiling));
  Put("desk", 2, 0.3, 0);
  Put("chair", 2, 0.6, 0, "o0", geometry::kPi);
  Put("lamp", 2, 0.4, 1);
  Put("box", 0.5, 3.5, 2);
  Put("tall", 1.2, 3.5, 3);  // overlaps the box
  const RoomMetrics with = Eval();
  const RoomMetrics without = EvaluateRoom(room_, layout_, nullptr);
  EXPECT_EQ(with.furniture, 4);  // the lamp hangs: not furniture
  EXPECT_EQ(without.furniture, with.furniture);
  EXPECT_EQ(without.placed, with.placed);
  EXPECT_EQ(with.col_objects, 2);
  EXPECT_EQ(without.col_objects, with.col_objects);
  EXPECT_EQ(without.col_between_groups, with.col_between_groups);
  EXPECT_DOUBLE_EQ(without.walkable, with.walkable);
}

TEST_F(MetricsTest, SeparatedHeightsDoNotCollide) {
  Put("box", 1, 1, 0);
  Put("box", 1.2, 1, 1);
  layout_.objects[1].transform.y = 1.0;  // stacked exactly on top: no vertical overlap
  const RoomMetrics m = EvaluateRoom(room_, layout_, &catalog_);
  EXPECT_EQ(m.col_objects, 0);
}

TEST_F(MetricsTest, DoorBlockAndReach) {
  room_.openings = {Door("d", 1.5, -0.05, 2.5, 0.05)};
  Put("box", 3.4, 3.4, 0);
  RoomMetrics m = Eval();
  EXPECT_EQ(m.doors, 1);
  EXPECT_EQ(m.doors_blocked, 0);
  EXPECT_EQ(m.doors_reached, 1);
  Put("box", 2.0, 0.9, 1);  // inside the 1 m deep clearance
  m = Eval();
  EXPECT_EQ(m.doors_blocked, 1);
}

TEST_F(MetricsTest, OnlyTallObjectsBlockWindows) {
  room_.openings = {Window("w", 0.5, -0.05, 3.5, 0.05, 0.9, 2.1)};
  Put("low", 1, 0.2, 0);
  Put("tall", 3, 0.3, 1);
  const RoomMetrics m = Eval();
  EXPECT_EQ(m.win_block, 1);
}

TEST_F(MetricsTest, WalkableAreaSplitByADivider) {
  RoomMetrics m = Eval();
  EXPECT_DOUBLE_EQ(m.walkable, 1.0);
  Put("wall", 1.0, 2, 0);  // wall-to-wall divider at x = 1: free strips of 0.8 m and 2.8 m
  m = Eval();
  EXPECT_GT(m.walkable, 0.7);
  EXPECT_LT(m.walkable, 0.85);
}

TEST_F(MetricsTest, UnplacedObjectsCountOnlyAsNotPlaced) {
  Put("box", 3.9, 3.9, 0);
  layout_.objects[0].placed = false;
  const RoomMetrics m = Eval();
  EXPECT_EQ(m.furniture, 1);
  EXPECT_EQ(m.placed, 0);
  EXPECT_EQ(m.oob, 0);
  EXPECT_DOUBLE_EQ(Summarize(std::vector<RoomMetrics>{m}).placed, 0.0);
}

}  // namespace
}  // namespace hl::eval
