#include "core/formats/sk_format.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/formats/internal/json.h"
#include "rapidjson/document.h"

namespace hl::formats {
namespace {

using ::testing::HasSubstr;

// The project's demo house in SK-format (tests/data/README.md, tests/data/generate_fixtures.py).
const std::string kDemo = std::string(HL_TEST_DATA_DIR) + "/reference/scenes/demo.json";

rapidjson::Document Parse(const std::string& text) {
  rapidjson::Document doc;
  doc.Parse<internal::kParseFlags>(text.data(), text.size());
  EXPECT_FALSE(doc.HasParseError());
  return doc;
}

// Every member of `original` appears in `written` with an equal value; objects recursively (so
// added members are allowed at any depth), arrays element by element.
void ExpectContains(const rapidjson::Value& original, const rapidjson::Value& written,
                    const std::string& path) {
  if (original.IsObject()) {
    ASSERT_TRUE(written.IsObject()) << path;
    for (auto it = original.MemberBegin(); it != original.MemberEnd(); ++it) {
      const std::string name = it->name.GetString();
      ASSERT_TRUE(written.HasMember(name.c_str())) << path << "." << name << " lost";
      ExpectContains(it->value, written[name.c_str()], path + "." + name);
    }
  } else if (original.IsArray()) {
    ASSERT_TRUE(written.IsArray()) << path;
    ASSERT_EQ(original.Size(), written.Size()) << path;
    for (rapidjson::SizeType i = 0; i < original.Size(); ++i) {
      ExpectContains(original[i], written[i], path + "[" + std::to_string(i) + "]");
    }
  } else {
    EXPECT_TRUE(original == written) << path << " changed";
  }
}

scene::RoomLayout IdentityLayout(const scene::Room& room) {
  scene::RoomLayout layout;
  layout.room_id = room.id;
  for (size_t i = 0; i < room.objects.size(); ++i) {
    const scene::Object& o = room.objects[i];
    scene::ObjectLayout ol;
    ol.object_id = o.id;
    ol.transform = o.transform;
    ol.placed = true;
    ol.group_id = static_cast<int>(i);
    ol.local_bbox = o.local_bbox.value_or(scene::Aabb3{});
    layout.objects.push_back(ol);
  }
  return layout;
}

TEST(SkFormatTest, ReadsReferenceDemoHouse) {
  ASSERT_TRUE(std::filesystem::is_regular_file(kDemo)) << "missing test data file " << kDemo;
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->file_name, "demo.json");
  ASSERT_EQ(scene->rooms.size(), 4u);
  for (const auto& room : scene->rooms) ASSERT_TRUE(room.ok()) << room.status();
  const scene::Room& bedroom = scene->rooms[0]->room;
  EXPECT_EQ(bedroom.id, "701_0");
  EXPECT_EQ(bedroom.type, "Bedroom");
  EXPECT_GT(bedroom.shape.SignedArea(), 0);  // counter-clockwise
  EXPECT_NEAR(bedroom.shape.Area(), 4.2 * 3.6, 1e-9);
  EXPECT_NEAR(bedroom.height, 2.65, 1e-9);
  // One window in objList, two doors only in blockList.
  ASSERT_EQ(bedroom.openings.size(), 3u);
  EXPECT_EQ(bedroom.openings[0].kind, scene::OpeningKind::kWindow);
  EXPECT_EQ(bedroom.openings[1].kind, scene::OpeningKind::kDoor);
  EXPECT_EQ(bedroom.openings[2].kind, scene::OpeningKind::kDoor);
  ASSERT_EQ(bedroom.objects.size(), 6u);
  const scene::Object& wardrobe = bedroom.objects[0];
  EXPECT_EQ(wardrobe.id, "701_2");
  EXPECT_EQ(wardrobe.model_id, "131");
  // rotate [pi, pi/2, pi] is a yaw of pi/2 (= orient).
  EXPECT_NEAR(wardrobe.transform.theta, geometry::kPi / 2, 1e-9);
  // The TV stand's [pi, 0, pi] is a yaw of pi.
  EXPECT_EQ(bedroom.objects[4].model_id, "103");
  EXPECT_NEAR(std::abs(bedroom.objects[4].transform.theta), geometry::kPi, 1e-9);
  // The world bbox of the scaled (0.9, 1, 0.9), turned wardrobe gives back the catalog's model
  // box (131: x +-0.9, z +-0.3, 2.2 m tall).
  ASSERT_TRUE(wardrobe.local_bbox.has_value());
  EXPECT_NEAR(wardrobe.local_bbox->max.x, 0.9, 2e-4);
  EXPECT_NEAR(wardrobe.local_bbox->min.z, -0.3, 2e-4);
  EXPECT_NEAR(wardrobe.local_bbox->max.y, 2.2, 1e-9);
  // Kitchen (five vertices, one collinear) and bathroom have no furniture; the bathroom's
  // inverted "empty" bbox leaves the document's coarseWallHeight.
  EXPECT_EQ(scene->rooms[1]->room.objects.size(), 0u);
  EXPECT_EQ(scene->rooms[1]->room.openings.size(), 2u);
  EXPECT_NEAR(scene->rooms[1]->room.shape.Area(), 2.8 * 2.4, 1e-9);
  EXPECT_EQ(scene->rooms[3]->room.objects.size(), 0u);
  EXPECT_NEAR(scene->rooms[3]->room.height, 2.6, 1e-9);
  // The L-shaped living room has 9 pieces, one window and three doors.
  const scene::Room& living = scene->rooms[2]->room;
  EXPECT_EQ(living.type, "LivingDiningRoom");
  EXPECT_NEAR(living.shape.Area(), 6.0 * 3.6 + 3.12 * 1.2, 1e-9);
  EXPECT_EQ(living.objects.size(), 9u);
  EXPECT_EQ(living.openings.size(), 4u);
}

TEST(SkFormatTest, IdentityRoundTripOfDemoLosesNothing) {
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  ASSERT_TRUE(scene.ok()) << scene.status();
  std::vector<scene::RoomLayout> layouts;
  for (const auto& room : scene->rooms) layouts.push_back(IdentityLayout(room->room));
  absl::StatusOr<std::string> written = WriteSkScene(*scene, layouts);
  ASSERT_TRUE(written.ok()) << written.status();

  absl::StatusOr<std::string> original_text = base::Env::Default()->ReadFile(kDemo);
  ASSERT_TRUE(original_text.ok());
  const rapidjson::Document original = Parse(*original_text);
  const rapidjson::Document out = Parse(*written);
  ExpectContains(original, out, "$");
  // The added fields are there.
  const rapidjson::Value& bed = out["rooms"][0]["objList"][2];
  EXPECT_TRUE(bed["placed"].GetBool());
  EXPECT_TRUE(bed["parentId"].IsNull());
  EXPECT_TRUE(bed.HasMember("localBbox"));
  EXPECT_TRUE(out["rooms"][0].HasMember("layoutStats"));
  // Windows and doors get no layout fields.
  EXPECT_FALSE(out["rooms"][0]["objList"][0].HasMember("placed"));

  // Reading the output gives the same rooms.
  absl::StatusOr<SkScene> again = ParseSkScene(*written, "demo.json");
  ASSERT_TRUE(again.ok()) << again.status();
  for (size_t r = 0; r < scene->rooms.size(); ++r) {
    const scene::Room& a = scene->rooms[r]->room;
    const scene::Room& b = again->rooms[r]->room;
    ASSERT_EQ(a.objects.size(), b.objects.size());
    for (size_t i = 0; i < a.objects.size(); ++i)
      EXPECT_EQ(a.objects[i].transform, b.objects[i].transform);
  }
}

TEST(SkFormatTest, OutputIsDeterministic) {
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  ASSERT_TRUE(scene.ok());
  std::vector<scene::RoomLayout> layouts = {IdentityLayout(scene->rooms[2]->room)};
  const std::string written = *WriteSkScene(*scene, layouts);
  EXPECT_EQ(written, *WriteSkScene(*scene, layouts));
  // Rooms without a layout are written unchanged.
  const rapidjson::Document out = Parse(written);
  const rapidjson::Document original = Parse(scene->source_json);
  EXPECT_TRUE(out["rooms"][0] == original["rooms"][0]);
  EXPECT_FALSE(out["rooms"][0].HasMember("layoutStats"));
  EXPECT_TRUE(out["rooms"][2].HasMember("layoutStats"));
}

TEST(SkFormatTest, TiltedObjectKeepsItsTiltAndTurnsByTheNewYaw) {
  const std::string room_json = R"({"id": "t", "roomShape": [[0, 0], [3, 0], [3, 3], [0, 3]],
      "objList": [{"id": "lamp", "modelId": "m", "translate": [1, 0, 1], "rotate": [0.2, 0.5, 0]}]})";
  absl::StatusOr<scene::Room> room = ParseSkRoom(room_json, "");
  ASSERT_TRUE(room.ok()) << room.status();
  const double yaw = room->objects[0].transform.theta;
  scene::RoomLayout layout = IdentityLayout(*room);
  layout.objects[0].transform.theta = yaw + 1.0;
  absl::StatusOr<std::string> written = WriteSkRoom(room_json, layout);
  ASSERT_TRUE(written.ok()) << written.status();
  absl::StatusOr<scene::Room> back = ParseSkRoom(*written, "");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_NEAR(back->objects[0].transform.theta, yaw + 1.0, 1e-9);
  const rapidjson::Document out = Parse(*written);
  EXPECT_GT(std::abs(out["objList"][0]["rotate"][0].GetDouble()) +
                std::abs(out["objList"][0]["rotate"][2].GetDouble()),
            0.1);  // still tilted
}

TEST(SkFormatTest, LayoutRoundTripChangesTransformsAsGiven) {
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  ASSERT_TRUE(scene.ok());
  const SkRoom& living = *scene->rooms[2];
  scene::RoomLayout layout = IdentityLayout(living.room);
  layout.layout_index = 3;
  layout.stats.crowding = 0.42;
  // Move the sofa (flat rotation) and turn a dining chair by 2.5 rad; the table is discarded.
  layout.objects[0].transform = {1.25, 0, -0.5, 2.5};
  layout.objects[3].transform.theta = -1.0;
  layout.objects[3].parent_id = living.room.objects[2].id;
  layout.objects[2].placed = false;
  absl::StatusOr<std::string> written = WriteSkRoom(living.source_json, layout);
  ASSERT_TRUE(written.ok()) << written.status();
  absl::StatusOr<scene::Room> room = ParseSkRoom(*written, "test");
  ASSERT_TRUE(room.ok()) << room.status();
  for (size_t i = 0; i < layout.objects.size(); ++i) {
    const scene::Transform& want = layout.objects[i].transform;
    const scene::Transform& got = room->objects[i].transform;
    EXPECT_NEAR(got.x, want.x, 1e-12);
    EXPECT_NEAR(got.z, want.z, 1e-12);
    EXPECT_NEAR(geometry::WrapAngle(got.theta - want.theta), 0, 1e-9) << i;
  }
  const rapidjson::Document out = Parse(*written);
  const rapidjson::Value& sofa = out["objList"][4];  // after the 4 openings
  ASSERT_STREQ(sofa["id"].GetString(), "701_18");
  EXPECT_DOUBLE_EQ(sofa["orient"].GetDouble(), 2.5);
  EXPECT_DOUBLE_EQ(sofa["translate"][0].GetDouble(), 1.25);
  EXPECT_FALSE(out["objList"][6]["placed"].GetBool());
  EXPECT_STREQ(out["objList"][7]["parentId"].GetString(), "701_20");
  EXPECT_EQ(out["layoutStats"]["layoutIndex"].GetInt(), 3);
  EXPECT_DOUBLE_EQ(out["layoutStats"]["crowding"].GetDouble(), 0.42);
}

TEST(SkFormatTest, WriteRejectsLayoutOfAnotherRoomOrUnknownObject) {
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  ASSERT_TRUE(scene.ok());
  const SkRoom& living = *scene->rooms[2];
  scene::RoomLayout layout = IdentityLayout(living.room);
  layout.room_id = "other";
  EXPECT_EQ(WriteSkRoom(living.source_json, layout).status().code(),
            absl::StatusCode::kInvalidArgument);
  layout = IdentityLayout(living.room);
  scene::ObjectLayout ghost;
  ghost.object_id = "ghost";
  layout.objects.push_back(ghost);
  EXPECT_THAT(std::string(WriteSkRoom(living.source_json, layout).status().message()),
              HasSubstr("ghost"));
  layout = IdentityLayout(living.room);
  layout.room_id = "nowhere";
  EXPECT_THAT(std::string(WriteSkScene(*scene, {layout}).status().message()), HasSubstr("nowhere"));
}

TEST(SkFormatTest, YawFromEulerMatchesThreeJsForms) {
  EXPECT_NEAR(YawFromEulerXyz({0, 0.3, 0}), 0.3, 1e-12);
  EXPECT_NEAR(YawFromEulerXyz({geometry::kPi, 0.3, geometry::kPi}), geometry::kPi - 0.3, 1e-12);
  EXPECT_NEAR(YawFromEulerXyz({-geometry::kPi, -0.3, geometry::kPi}), -(geometry::kPi - 0.3),
              1e-12);
}

TEST(SkFormatTest, LocalBboxUndoesRotationAndScale) {
  const scene::Aabb3 local{{-0.5, 0, -0.2}, {0.5, 0.8, 0.2}};
  const scene::Vec3 scale{1.2, 1.1, 0.9};
  for (double theta : {0.0, 0.3, 1.2, 2.0, -2.9}) {
    const scene::Transform t{1.5, 0.1, -2.0, theta};
    const scene::Aabb3 back = LocalBboxFromWorld(WorldBbox(local, scale, t), scale, t);
    EXPECT_NEAR(back.min.x, local.min.x, 1e-9) << theta;
    EXPECT_NEAR(back.max.z, local.max.z, 1e-9) << theta;
    EXPECT_NEAR(back.max.y, local.max.y, 1e-9) << theta;
  }
}

TEST(SkFormatTest, DerivesMissingIdsAndSaysSo) {
  const std::string doc = R"({"rooms": [{"roomShape": [[0,0],[3,0],[3,3],[0,3]],
      "objList": [{"modelId": "m1", "translate": [1, 0, 1]}]}]})";
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "x.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_TRUE(scene->rooms[0].ok()) << scene->rooms[0].status();
  const scene::Room& room = scene->rooms[0]->room;
  EXPECT_EQ(room.id, "x_0");
  EXPECT_EQ(room.objects[0].id, "x_0/0");
  EXPECT_NEAR(room.height, 2.8, 1e-12);
  scene::RoomLayout layout = IdentityLayout(room);
  absl::StatusOr<std::string> written = WriteSkScene(*scene, {layout});
  ASSERT_TRUE(written.ok()) << written.status();
  const rapidjson::Document out = Parse(*written);
  EXPECT_STREQ(out["rooms"][0]["id"].GetString(), "x_0");
  EXPECT_STREQ(out["rooms"][0]["objList"][0]["id"].GetString(), "x_0/0");
}

}  // namespace
}  // namespace hl::formats
