// Real 3D-FRONT rooms through the engine: a ceiling lamp keeps the height the house hung it at
// (its tier comes from the one category table, scene::DefaultTierForCategory, and from the data),
// while the floor furniture is re-arranged on the floor.
#include <gtest/gtest.h>

#include "core/formats/front_house.h"
#include "core/layout/in_process.h"
#include "store/prior_store.h"

namespace hl::layout {
namespace {

// One 4 x 4 m bedroom: a bed, a nightstand, a pendant lamp hung at 2.35 m and a wall lamp.
constexpr char kHouse[] = R"({
  "uid": "house-lamp",
  "furniture": [
    {"uid": "f-bed", "jid": "bed-model", "valid": true, "bbox": [1.6, 1.0, 2.0]},
    {"uid": "f-ns", "jid": "ns-model", "valid": true, "bbox": [0.5, 0.55, 0.4]},
    {"uid": "f-pendant", "jid": "pendant-model", "valid": true, "bbox": [0.6, 0.4, 0.6]},
    {"uid": "f-sconce", "jid": "sconce-model", "valid": true, "bbox": [0.2, 0.3, 0.15]}
  ],
  "mesh": [
    {"uid": "floor", "type": "Floor", "xyz": [0,0,0, 4,0,0, 4,0,4, 0,0,4], "faces": [0,1,2, 0,2,3]},
    {"uid": "wall", "type": "WallInner", "xyz": [0,0,0, 4,0,0, 4,2.8,0], "faces": [0,1,2]}
  ],
  "scene": {"uid": "s", "room": [
    {"type": "Bedroom", "instanceid": "Bedroom-1", "children": [
       {"ref": "floor", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "wall", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-bed", "instanceid": "bed", "pos": [2,0,1.2], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-ns", "instanceid": "ns", "pos": [3.3,0,0.3], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-pendant", "instanceid": "pendant", "pos": [2,2.35,2], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-sconce", "instanceid": "sconce", "pos": [0.5,1.6,0.08], "rot": [0,0,0,1], "scale": [1,1,1]}
     ]}
  ]}
})";

constexpr char kModelInfo[] = R"([
  {"model_id": "bed-model", "super-category": "Bed", "category": "Double Bed"},
  {"model_id": "ns-model", "super-category": "Cabinet/Shelf/Desk", "category": "Nightstand"},
  {"model_id": "pendant-model", "super-category": "Lighting", "category": "Pendant Lamp"},
  {"model_id": "sconce-model", "super-category": "Lighting", "category": "Wall Lamp"}
])";

TEST(FrontLampTest, ACeilingLampKeepsItsHeightAndTheFloorFurnitureStaysOnTheFloor) {
  absl::StatusOr<formats::FrontModelInfo> info =
      formats::ParseFrontModelInfo(kModelInfo, "model_info.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<formats::FrontHouse> house =
      formats::ParseFrontHouse(kHouse, "house.json", &*info);
  ASSERT_TRUE(house.ok()) << house.status();
  ASSERT_EQ(house->rooms.size(), 1u);
  ASSERT_TRUE(house->rooms[0].ok()) << house->rooms[0].status();
  const scene::Room& room = *house->rooms[0];
  ASSERT_NE(house->catalog.Find("pendant-model"), nullptr);
  EXPECT_EQ(house->catalog.Find("pendant-model")->tier, scene::Tier::kCeiling);
  EXPECT_EQ(house->catalog.Find("sconce-model")->tier, scene::Tier::kWall);
  EXPECT_EQ(house->catalog.Find("bed-model")->tier, scene::Tier::kFloor);

  std::unique_ptr<store::PriorStore> store = store::NewMemoryStore();
  store::WriteBatch batch;
  batch.version = 1;
  for (const std::string& id : house->catalog.SortedIds()) {
    batch.models.push_back(*house->catalog.Find(id));
  }
  ASSERT_TRUE(store->Write(batch).ok());
  ASSERT_TRUE(store->PutMeta({1, "test", ""}).ok());
  absl::StatusOr<scene::RoomLayout> layout =
      LayoutRoomInProcess(room, *store, store.get(), LayoutOptions{}, priors::HyperOptions{}, 7);
  ASSERT_TRUE(layout.ok()) << layout.status();
  ASSERT_EQ(layout->objects.size(), room.objects.size());
  for (size_t i = 0; i < room.objects.size(); ++i) {
    const scene::ObjectLayout& o = layout->objects[i];
    SCOPED_TRACE(o.object_id);
    EXPECT_TRUE(o.placed);
    if (o.object_id == "pendant") {
      EXPECT_DOUBLE_EQ(o.transform.y, 2.35);
      EXPECT_DOUBLE_EQ(o.transform.x, 2.0);
    } else if (o.object_id == "sconce") {
      EXPECT_NEAR(o.transform.y, 1.6, 1e-9);  // hung at its own height on a wall
    } else {
      EXPECT_DOUBLE_EQ(o.transform.y, 0.0);
    }
  }
}

}  // namespace
}  // namespace hl::layout
