#include "core/scene/scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/base/random.h"
#include "tests/testing/scene_builders.h"

namespace hl::scene {
namespace {

using geometry::kPi;

Room SquareRoom() {
  Room room = ::hl::testing::RectRoom("r1", 4, 4);
  room.objects.push_back(
      {"bed", "m-bed", {1, 1, 1}, {2, 0, 2, 0}, Aabb3{{-1, 0, -1}, {1, 0.5, 1}}, "bed"});
  return room;
}

TEST(TransformTest, ComposeThenRelativeIsIdentity) {
  const Transform parent{1.0, 0.2, -2.0, 0.7};
  const Transform child{0.5, 0.4, 1.5, -2.9};
  const Transform world = Compose(parent, child);
  const Transform back = Relative(parent, world);
  EXPECT_NEAR(back.x, child.x, 1e-12);
  EXPECT_NEAR(back.y, child.y, 1e-12);
  EXPECT_NEAR(back.z, child.z, 1e-12);
  EXPECT_NEAR(back.theta, child.theta, 1e-12);
}

TEST(TransformTest, ChildInFrontOfRotatedParent) {
  // Turned by +90 degrees, local +z maps to world +x (x' = cos t x + sin t z).
  const Transform world = Compose({0, 0, 0, kPi / 2}, {0, 0, 1, 0});
  EXPECT_NEAR(world.x, 1, 1e-12);
  EXPECT_NEAR(world.z, 0, 1e-12);
}

TEST(FootprintTest, OffCentreModelBoxIsRotatedWithTheObject) {
  const Aabb3 box{{0, 0, 0}, {2, 1, 1}};  // centre (1, 0.5) in model space
  const Obb fp = Footprint(box, {1, 1, 1}, {10, 0, 10, kPi / 2});
  // Rotate((1, 0.5), pi/2) = (0.5, -1).
  EXPECT_NEAR(fp.center.x, 10.5, 1e-12);
  EXPECT_NEAR(fp.center.z, 9.0, 1e-12);
  EXPECT_NEAR(fp.half.x, 1.0, 1e-12);
  EXPECT_NEAR(fp.half.z, 0.5, 1e-12);
  EXPECT_NEAR(TopHeight(box, {1, 2, 1}, {0, 0.5, 0, 0}), 2.5, 1e-12);
}

TEST(CategoryDefaultsTest, TiersAndDominance) {
  EXPECT_EQ(DefaultTierForCategory("Rug"), Tier::kRug);
  EXPECT_EQ(DefaultTierForCategory("Wall_Picture"), Tier::kWall);
  EXPECT_EQ(DefaultTierForCategory("laptop"), Tier::kSurface);
  EXPECT_EQ(DefaultTierForCategory("Floor Lamp"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("Ceiling Lamp"), Tier::kCeiling);
  EXPECT_EQ(DefaultTierForCategory("Double_Bed"), Tier::kFloor);
  EXPECT_TRUE(DefaultDominantForCategory("Double_Bed"));
  EXPECT_TRUE(DefaultDominantForCategory("Coffee Table"));
  EXPECT_TRUE(DefaultDominantForCategory("TV_Stand"));
  EXPECT_FALSE(DefaultDominantForCategory("Nightstand"));
  EXPECT_FALSE(DefaultDominantForCategory("Bedside Table"));
  EXPECT_FALSE(DefaultDominantForCategory("Chair"));
}

TEST(ModelCatalogTest, FindAndSortedIds) {
  ModelCatalog catalog;
  catalog.Add({"b", "Chair", {}, Tier::kFloor, false});
  catalog.Add({"a", "Table", {}, Tier::kFloor, true});
  catalog.Add({"b", "Stool", {}, Tier::kFloor, false});
  ASSERT_NE(catalog.Find("b"), nullptr);
  EXPECT_EQ(catalog.Find("b")->category, "Stool");
  EXPECT_EQ(catalog.Find("zzz"), nullptr);
  EXPECT_EQ(catalog.SortedIds(), (std::vector<std::string>{"a", "b"}));
}

TEST(ValidateRoomTest, AcceptsAValidRoom) { EXPECT_TRUE(ValidateRoom(SquareRoom()).ok()); }

TEST(ValidateRoomTest, ErrorsNameTheRoomAndTheField) {
  Room crossing = SquareRoom();
  crossing.shape = Polygon({{0, 0}, {4, 4}, {4, 0}, {0, 4}});
  absl::Status s = ValidateRoom(crossing);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("room 'r1'"), absl::string_view::npos);
  EXPECT_NE(s.message().find("roomShape"), absl::string_view::npos);

  Room nan = SquareRoom();
  nan.objects[0].transform.x = std::nan("");
  s = ValidateRoom(nan);
  EXPECT_NE(s.message().find("objects[0].translate"), absl::string_view::npos) << s;

  Room huge = SquareRoom();
  huge.objects[0].local_bbox = Aabb3{{-3, 0, -3}, {3, 1, 3}};
  s = ValidateRoom(huge);
  EXPECT_NE(s.message().find("exceeds floor area"), absl::string_view::npos) << s;

  Room duplicate = SquareRoom();
  duplicate.objects.push_back(duplicate.objects[0]);
  s = ValidateRoom(duplicate);
  EXPECT_NE(s.message().find("duplicate id 'bed'"), absl::string_view::npos) << s;

  Room negative = SquareRoom();
  negative.objects[0].scale.y = -1;
  EXPECT_NE(ValidateRoom(negative).message().find("objects[0].scale"), absl::string_view::npos);
}

TEST(RngTest, SameSeedSameStreamAndUnbiasedRange) {
  base::Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.Next(), b.Next());
  EXPECT_NE(a.Next(), c.Next());
  int counts[3] = {0, 0, 0};
  base::Rng r(7);
  for (int i = 0; i < 30000; ++i) ++counts[r.Below(3)];
  for (int k : counts) EXPECT_NEAR(k, 10000, 400);
  EXPECT_EQ(base::SeedFor(1, "room", 0), base::SeedFor(1, "room", 0));
  EXPECT_NE(base::SeedFor(1, "room", 0), base::SeedFor(1, "room", 1));
  EXPECT_NE(base::SeedFor(1, "room", 0), base::SeedFor(2, "room", 0));
}

}  // namespace
}  // namespace hl::scene
