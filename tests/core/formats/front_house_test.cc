#include "core/formats/front_house.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "absl/strings/str_replace.h"
#include "tests/testing/test_data.h"

namespace hl::formats {
namespace {

using geometry::Vec2;
using ::testing::HasSubstr;

// Reads tests/data/front/house_l.json, a small 3D-FRONT house made for the tests, and its
// model_info.json. Room "Bedroom-1" has an L-shaped floor (4 x 4 without the 2 x 2 quadrant at
// x, z > 2) from two Floor meshes, 7 triangles, a T-junction at (1, 2) and vertices that differ by
// 1e-6 m between the meshes; a door mesh, a window furniture entry and three furniture items with
// rotations. "Study-2" has one furniture item (skipped), "Hall-3" a child scaled by 10 (rejected).
class FrontHouseTest : public ::testing::Test {
 protected:
  const std::string house_ = ::hl::testing::ReadTestData("front/house_l.json");
  const std::string model_info_ = ::hl::testing::ReadTestData("front/model_info.json");
};

TEST_F(FrontHouseTest, ReadsLShapedRoomWithOpeningsAndFurniture) {
  absl::StatusOr<FrontModelInfo> info = ParseFrontModelInfo(model_info_, "model_info.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(house_, "house.json", &*info);
  ASSERT_TRUE(house.ok()) << house.status();
  EXPECT_EQ(house->house_id, "house-1");
  ASSERT_EQ(house->rooms.size(), 2u);  // Study-2 skipped
  ASSERT_TRUE(house->rooms[0].ok()) << house->rooms[0].status();
  const scene::Room& room = *house->rooms[0];
  EXPECT_EQ(room.id, "Bedroom-1");
  EXPECT_EQ(room.type, "Bedroom");
  // The outer boundary: 6 corners (collinear (2,0), (0,2) and the T-junction dropped), CCW.
  EXPECT_EQ(room.shape.size(), 6u);
  EXPECT_NEAR(room.shape.Area(), 12.0, 1e-4);
  EXPECT_GT(room.shape.SignedArea(), 0);
  EXPECT_FALSE(geometry::Contains(room.shape, Vec2{3, 3}));
  EXPECT_TRUE(geometry::Contains(room.shape, Vec2{1, 3}));
  EXPECT_NEAR(room.height, 2.7, 1e-12);

  ASSERT_EQ(room.openings.size(),
            2u);  // the door mesh and the window furniture; the empty mesh skipped
  EXPECT_EQ(room.openings[0].kind, scene::OpeningKind::kDoor);
  EXPECT_NEAR(room.openings[0].box.min.z, 0.5, 1e-12);
  EXPECT_NEAR(room.openings[0].box.max.y, 2.1, 1e-12);
  EXPECT_EQ(room.openings[1].kind, scene::OpeningKind::kWindow);
  EXPECT_NEAR(room.openings[1].box.min.x, 0.5, 1e-12);
  EXPECT_NEAR(room.openings[1].box.max.y, 2.1, 1e-12);

  ASSERT_EQ(room.objects.size(), 3u);  // invalid and size-less furniture left out
  const scene::Object& bed = room.objects[0];
  EXPECT_EQ(bed.id, "furniture/0");
  EXPECT_EQ(bed.model_id, "bed-model");
  EXPECT_NEAR(bed.transform.theta, geometry::kPi / 2, 1e-12);
  EXPECT_NEAR(bed.transform.x, 1, 1e-12);
  EXPECT_NEAR(room.objects[1].scale.y, 1.1, 1e-12);
  EXPECT_NEAR(room.objects[2].transform.theta, -geometry::kPi / 2, 1e-12);
  // Every piece stands inside the L.
  for (const scene::Object& o : room.objects) {
    EXPECT_TRUE(
        geometry::Contains(room.shape, scene::Footprint(*o.local_bbox, o.scale, o.transform), 1e-6))
        << o.id;
  }

  // Catalog: sizes from bbox/size, categories from model_info (super-category when null).
  const scene::Model* m = house->catalog.Find("bed-model");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->category, "King-size Bed");
  EXPECT_TRUE(m->dominant);
  EXPECT_NEAR(m->bbox.max.z, 1.0, 1e-12);
  EXPECT_EQ(house->catalog.Find("wardrobe-model")->category, "Cabinet/Shelf/Desk");
  EXPECT_EQ(house->catalog.Find("window-model"), nullptr);  // openings are not furniture models
  ASSERT_EQ(house->catalog_errors.size(), 1u);
  EXPECT_THAT(std::string(house->catalog_errors[0].message()), HasSubstr("nosize-model"));

  ASSERT_EQ(house->skipped.size(), 1u);
  EXPECT_EQ(house->skipped[0].room_id, "Study-2");
  EXPECT_THAT(house->skipped[0].reason, HasSubstr("1 furniture"));
  ASSERT_FALSE(house->rooms[1].ok());
  EXPECT_THAT(std::string(house->rooms[1].status().message()),
              HasSubstr("file 'house.json': room 'Hall-3': children[1].scale: 10 outside"));
}

TEST_F(FrontHouseTest, ToolboxModelInfoGivesSizesInCentimetres) {
  const std::string info_text = R"({"nosize-model": {"category_id": "Armchair",
      "boundingBox": {"xLen": 80, "yLen": 90, "zLen": 85}}})";
  absl::StatusOr<FrontModelInfo> info = ParseFrontModelInfo(info_text, "toolbox.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(house_, "house.json", &*info);
  ASSERT_TRUE(house.ok());
  EXPECT_TRUE(house->catalog_errors.empty());
  const scene::Model* m = house->catalog.Find("nosize-model");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->category, "Armchair");
  EXPECT_NEAR(m->bbox.Size().x, 0.8, 1e-12);
  EXPECT_NEAR(m->bbox.max.y, 0.9, 1e-12);
  // The size-less item is now furniture too, and so is the window entry: this model_info does not
  // say it is a window.
  EXPECT_EQ(house->rooms[0]->objects.size(), 5u);
  // Without model_info, the furniture entry gives no category.
  absl::StatusOr<FrontHouse> bare = ParseFrontHouse(house_, "house.json");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare->catalog.Find("bed-model")->category, "unknown");
}

TEST_F(FrontHouseTest, BadInputNamesFileRoomAndField) {
  EXPECT_THAT(std::string(ParseFrontHouse("{\"scene\": {\"room\": [", "h.json").status().message()),
              HasSubstr("h.json"));
  EXPECT_THAT(std::string(ParseFrontHouse("{\"furniture\": []}", "h.json").status().message()),
              HasSubstr("scene.room: missing"));
  std::string nan_house =
      absl::StrReplaceAll(house_, {{"\"pos\": [1.8,0,0.3]", "\"pos\": [1.8,NaN,0.3]"}});
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(nan_house, "h.json");
  ASSERT_TRUE(house.ok());
  EXPECT_THAT(std::string(house->rooms[0].status().message()),
              HasSubstr("room 'Bedroom-1': children[6].pos: [1] is not finite"));
  std::string bad_face = absl::StrReplaceAll(house_, {{"[0,1,4, 0,4,5,", "[0,1,40, 0,4,5,"}});
  house = ParseFrontHouse(bad_face, "h.json");
  ASSERT_TRUE(house.ok());
  EXPECT_THAT(std::string(house->rooms[0].status().message()),
              HasSubstr("mesh 'floor-a'.faces[2]"));
  // The other rooms still come through.
  EXPECT_EQ(house->skipped.size(), 1u);
}

// One floor mesh referenced thousands of times (a small file): the room is refused once its floor
// passes the triangle limit, before the outline's union (quadratic in triangles) is tried.
TEST_F(FrontHouseTest, AFloorOfTooManyTrianglesIsTheRoomsError) {
  const std::string child =
      "{\"ref\": \"floor-a\", \"instanceid\": \"mesh/0\", \"pos\": [0,0,0], \"rot\": "
      "[0,0,0,1], \"scale\": [1,1,1]},";
  std::string repeated;
  for (int i = 0; i < 5000; ++i) repeated += child;
  const std::string many = absl::StrReplaceAll(house_, {{child, repeated}});
  ASSERT_GT(many.size(), house_.size() + 100000);
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(many, "h.json");
  ASSERT_TRUE(house.ok()) << house.status();
  EXPECT_THAT(std::string(house->rooms[0].status().message()),
              HasSubstr("more than 10000 triangles"));
  EXPECT_THAT(std::string(house->rooms[0].status().message()), HasSubstr("Bedroom-1"));
}

}  // namespace
}  // namespace hl::formats
