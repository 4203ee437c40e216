// Real 3D-FRONT rooms through the engine: a ceiling lamp keeps the height the house hung it at
// (its tier comes from the one category table, scene::DefaultTierForCategory, and from the data),
// while the floor furniture is re-arranged on the floor.
#include <gtest/gtest.h>

#include "core/formats/front_house.h"
#include "core/layout/in_process.h"
#include "store/prior_store.h"
#include "tests/testing/test_data.h"

namespace hl::layout {
namespace {

// tests/data/front/house_lamp.json: one 4 x 4 m bedroom with a bed, a nightstand, a pendant lamp
// hung at 2.35 m and a wall lamp.
TEST(FrontLampTest, ACeilingLampKeepsItsHeightAndTheFloorFurnitureStaysOnTheFloor) {
  absl::StatusOr<formats::FrontModelInfo> info = formats::ParseFrontModelInfo(
      ::hl::testing::ReadTestData("front/model_info_lamp.json"), "model_info.json");
  ASSERT_TRUE(info.ok()) << info.status();
  absl::StatusOr<formats::FrontHouse> house = formats::ParseFrontHouse(
      ::hl::testing::ReadTestData("front/house_lamp.json"), "house.json", &*info);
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
