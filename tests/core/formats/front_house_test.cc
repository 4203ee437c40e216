#include "core/formats/front_house.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "absl/strings/str_replace.h"

namespace hl::formats {
namespace {

using geometry::Vec2;
using ::testing::HasSubstr;

// A small 3D-FRONT house written for this test. Room "Bedroom-1" has an L-shaped floor (4 x 4
// without the 2 x 2 quadrant at x, z > 2) from two Floor meshes, 7 triangles, a T-junction at
// (1, 2) and vertices that differ by 1e-6 m between the meshes; a door mesh, a window furniture
// entry and three furniture items with rotations. "Study-2" has one furniture item (skipped),
// "Hall-3" a child scaled by 10 (rejected).
constexpr char kHouse[] = R"({
  "uid": "house-1", "jobid": "j", "design_version": "1", "code_version": "1",
  "furniture": [
    {"uid": "f-bed", "jid": "bed-model", "valid": true, "bbox": [1.6, 1.0, 2.0], "title": "bed"},
    {"uid": "f-ns", "jid": "ns-model", "valid": true, "size": [0.5, 0.55, 0.4]},
    {"uid": "f-wardrobe", "jid": "wardrobe-model", "valid": true, "bbox": [1.2, 2.1, 0.6]},
    {"uid": "f-window", "jid": "window-model", "valid": true, "bbox": [1.0, 1.2, 0.1]},
    {"uid": "f-broken", "jid": "broken-model", "valid": false, "bbox": [1, 1, 1]},
    {"uid": "f-nosize", "jid": "nosize-model", "valid": true}
  ],
  "mesh": [
    {"uid": "floor-a", "jid": "", "type": "Floor",
     "xyz": [0,0,0, 2,0,0, 4,0,0, 4,0,2, 2,0,2, 0,0,2],
     "faces": [0,1,4, 0,4,5, 1,2,3, 1,3,4], "normal": [], "uv": []},
    {"uid": "floor-b", "jid": "", "type": "Floor",
     "xyz": [0.000001,0,2, 1,0,2, 2.000001,0,2.000001, 2,0,4, 0,0,4],
     "faces": [0,1,4, 1,2,3, 1,3,4]},
    {"uid": "wall-1", "type": "WallInner", "xyz": [0,0,0, 4,0,0, 4,2.7,0], "faces": [0,1,2]},
    {"uid": "door-1", "type": "Door", "xyz": [3.9,0,0.5, 4.1,0,0.5, 4.1,2.1,1.4, 3.9,2.1,1.4], "faces": [0,1,2, 0,2,3]},
    {"uid": "window-empty", "type": "Window", "xyz": [], "faces": []},
    {"uid": "floor-s", "type": "Floor", "xyz": [10,0,0, 13,0,0, 13,0,3, 10,0,3], "faces": [0,1,2, 0,2,3]}
  ],
  "scene": {"uid": "s", "room": [
    {"type": "Bedroom", "instanceid": "Bedroom-1", "size": 12, "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1],
     "children": [
       {"ref": "floor-a", "instanceid": "mesh/0", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "floor-b", "instanceid": "mesh/1", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "wall-1", "instanceid": "mesh/2", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "door-1", "instanceid": "mesh/3", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "window-empty", "instanceid": "mesh/4"},
       {"ref": "f-bed", "instanceid": "furniture/0", "pos": [1,0,1], "rot": [0,0.7071067811865476,0,0.7071067811865476], "scale": [1,1,1]},
       {"ref": "f-ns", "instanceid": "furniture/1", "pos": [1.8,0,0.3], "rot": [0,0,0,1], "scale": [1,1.1,1]},
       {"ref": "f-wardrobe", "instanceid": "furniture/2", "pos": [0.35,0,3.0], "rot": [0,-0.7071067811865476,0,0.7071067811865476], "scale": [1,1,1]},
       {"ref": "f-window", "instanceid": "furniture/3", "pos": [1,0.9,-0.05], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-broken", "instanceid": "furniture/4", "pos": [1,0,1]},
       {"ref": "f-nosize", "instanceid": "furniture/5", "pos": [1,0,1]}
     ]},
    {"type": "Study", "instanceid": "Study-2", "children": [
       {"ref": "floor-s", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-ns", "instanceid": "furniture/0", "pos": [11,0,1], "rot": [0,0,0,1], "scale": [1,1,1]}]},
    {"type": "Hall", "instanceid": "Hall-3", "children": [
       {"ref": "floor-s", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-ns", "instanceid": "furniture/0", "pos": [11,0,1], "rot": [0,0,0,1], "scale": [10,1,1]},
       {"ref": "f-bed", "instanceid": "furniture/1", "pos": [12,0,1], "rot": [0,0,0,1], "scale": [1,1,1]}]}
  ]}
})";

constexpr char kModelInfoList[] = R"([
  {"model_id": "bed-model", "super-category": "Bed", "category": "King-size Bed", "style": "Modern"},
  {"model_id": "ns-model", "super-category": "Cabinet/Shelf/Desk", "category": "Nightstand"},
  {"model_id": "wardrobe-model", "super-category": "Cabinet/Shelf/Desk", "category": null},
  {"model_id": "window-model", "super-category": "Others", "category": "Window"}
])";

TEST(FrontHouseTest, ReadsLShapedRoomWithOpeningsAndFurniture) {
  absl::StatusOr<FrontModelInfo> info = ParseFrontModelInfo(kModelInfoList, "model_info.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(kHouse, "house.json", &*info);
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

TEST(FrontHouseTest, ToolboxModelInfoGivesSizesInCentimetres) {
  const std::string info_text = R"({"nosize-model": {"category_id": "Armchair",
      "boundingBox": {"xLen": 80, "yLen": 90, "zLen": 85}}})";
  absl::StatusOr<FrontModelInfo> info = ParseFrontModelInfo(info_text, "toolbox.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(kHouse, "house.json", &*info);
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
  absl::StatusOr<FrontHouse> bare = ParseFrontHouse(kHouse, "house.json");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare->catalog.Find("bed-model")->category, "unknown");
}

TEST(FrontHouseTest, BadInputNamesFileRoomAndField) {
  EXPECT_THAT(std::string(ParseFrontHouse("{\"scene\": {\"room\": [", "h.json").status().message()),
              HasSubstr("h.json"));
  EXPECT_THAT(std::string(ParseFrontHouse("{\"furniture\": []}", "h.json").status().message()),
              HasSubstr("scene.room: missing"));
  std::string nan_house =
      absl::StrReplaceAll(kHouse, {{"\"pos\": [1.8,0,0.3]", "\"pos\": [1.8,NaN,0.3]"}});
  absl::StatusOr<FrontHouse> house = ParseFrontHouse(nan_house, "h.json");
  ASSERT_TRUE(house.ok());
  EXPECT_THAT(std::string(house->rooms[0].status().message()),
              HasSubstr("room 'Bedroom-1': children[6].pos: [1] is not finite"));
  std::string bad_face = absl::StrReplaceAll(kHouse, {{"[0,1,4, 0,4,5,", "[0,1,40, 0,4,5,"}});
  house = ParseFrontHouse(bad_face, "h.json");
  ASSERT_TRUE(house.ok());
  EXPECT_THAT(std::string(house->rooms[0].status().message()),
              HasSubstr("mesh 'floor-a'.faces[2]"));
  // The other rooms still come through.
  EXPECT_EQ(house->skipped.size(), 1u);
}

}  // namespace
}  // namespace hl::formats
