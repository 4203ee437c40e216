// A document with a rejected room (NaN / Infinity in its JSON) is still written back: the good
// rooms get their layouts, the rejected one is kept as read.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/formats/sk_format.h"
#include "rapidjson/document.h"

namespace hl::formats {
namespace {

using ::testing::HasSubstr;

constexpr char kDocument[] = R"({"rooms": [
    {"id": "good", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]],
     "objList": [{"id": "bed", "modelId": "m1", "translate": [2, 0, 1.5], "rotate": [0, 0, 0]}]},
    {"id": "nan", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]],
     "objList": [{"id": "chair", "modelId": "m2", "translate": [1, NaN, 1]}]},
    {"id": "inf", "roomShape": [[0, 0], [-Infinity, 0], [4, 3]]}]})";

scene::RoomLayout GoodLayout() {
  scene::RoomLayout layout;
  layout.room_id = "good";
  layout.seed = 9;
  scene::ObjectLayout bed;
  bed.object_id = "bed";
  bed.transform = {1.25, 0, 1.5, 0.5};
  bed.placed = true;
  bed.group_id = 0;
  bed.local_bbox = {{-1, 0, -0.8}, {1, 0.5, 0.8}};
  layout.objects.push_back(bed);
  return layout;
}

TEST(WriteRejectedRoomTest, GoodRoomsAreWrittenAndTheRejectedOnesKept) {
  absl::StatusOr<SkScene> scene = ParseSkScene(kDocument, "mixed.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->rooms.size(), 3u);
  ASSERT_TRUE(scene->rooms[0].ok());
  EXPECT_FALSE(scene->rooms[1].ok());
  EXPECT_FALSE(scene->rooms[2].ok());

  const scene::RoomLayout layout = GoodLayout();
  absl::StatusOr<std::string> written = WriteSkScene(*scene, {&layout, 1});
  ASSERT_TRUE(written.ok()) << written.status();

  // Read back: the good room has its new pose, the rejected rooms their non-finite numbers.
  rapidjson::Document doc;
  doc.Parse<rapidjson::kParseNanAndInfFlag>(written->c_str());
  ASSERT_FALSE(doc.HasParseError()) << *written;
  const rapidjson::Value& rooms = doc["rooms"];
  ASSERT_EQ(rooms.Size(), 3u);
  const rapidjson::Value& bed = rooms[0]["objList"][0];
  EXPECT_EQ(bed["translate"][0].GetDouble(), 1.25);
  EXPECT_TRUE(bed["placed"].GetBool());
  EXPECT_TRUE(rooms[0].HasMember("layoutStats"));
  EXPECT_TRUE(std::isnan(rooms[1]["objList"][0]["translate"][1].GetDouble()));
  EXPECT_FALSE(rooms[1].HasMember("layoutStats"));
  const double inf = rooms[2]["roomShape"][1][0].GetDouble();
  EXPECT_TRUE(std::isinf(inf) && inf < 0);

  // And the formats reader takes its own output: same verdicts as the first read.
  absl::StatusOr<SkScene> again = ParseSkScene(*written, "mixed.json");
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->rooms.size(), 3u);
  ASSERT_TRUE(again->rooms[0].ok());
  EXPECT_EQ(again->rooms[0]->room.objects[0].transform.x, 1.25);
  EXPECT_THAT(std::string(again->rooms[1].status().message()),
              HasSubstr("room 'nan': objList[0].translate"));
  EXPECT_THAT(std::string(again->rooms[2].status().message()), HasSubstr("room 'inf': roomShape"));
}

TEST(WriteRejectedRoomTest, LayoutForTheRejectedRoomIsStillAnError) {
  absl::StatusOr<SkScene> scene = ParseSkScene(kDocument, "mixed.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  scene::RoomLayout layout;
  layout.room_id = "nan";
  absl::StatusOr<std::string> written = WriteSkScene(*scene, {&layout, 1});
  ASSERT_FALSE(written.ok());
  EXPECT_THAT(std::string(written.status().message()),
              HasSubstr("room 'nan' has a layout but was rejected"));
}

}  // namespace
}  // namespace hl::formats
