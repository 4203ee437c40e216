// WriteSkScene writes the same bytes from a scene's kept document (SkReadOptions::keep_document,
// what `hyperlayout layout` reads) as from its source text, and both equal the document with each
// laid-out room replaced by WriteSkRoom's rewrite of it: on the test data and on random rooms.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/formats/internal/json.h"
#include "core/formats/sk_format.h"
#include "rapidjson/document.h"

namespace hl::formats {
namespace {

const std::string kDemo = std::string(HL_TEST_DATA_DIR) + "/reference/scenes/demo.json";

constexpr SkReadOptions kDocumentOnly{.source_json = false, .keep_document = true};

// The written document as it is defined: the source text with every room that has a layout
// replaced by WriteSkRoom's rewrite of that room.
std::string ReferenceWrite(const SkScene& scene, const std::vector<scene::RoomLayout>& layouts) {
  rapidjson::Document doc;
  EXPECT_TRUE(internal::ParseJson(scene.source_json, "reference", doc).ok());
  rapidjson::Value& rooms = doc["rooms"];
  for (rapidjson::SizeType i = 0; i < rooms.Size(); ++i) {
    for (const scene::RoomLayout& layout : layouts) {
      const rapidjson::Value* id = internal::FindMember(rooms[i], "id");
      if (id == nullptr || !id->IsString() || layout.room_id != id->GetString()) continue;
      absl::StatusOr<std::string> room = WriteSkRoom(internal::ToJson(rooms[i]), layout);
      EXPECT_TRUE(room.ok()) << room.status();
      rapidjson::Document rewritten;
      EXPECT_TRUE(internal::ParseJson(*room, "reference room", rewritten).ok());
      rooms[i].CopyFrom(rewritten, doc.GetAllocator());
    }
  }
  return internal::ToJson(doc);
}

// Parses `text` both ways and expects the same output (or the same error) from both, and the
// reference's bytes when it succeeds.
void ExpectSameWrites(const std::string& text, const std::vector<scene::RoomLayout>& layouts,
                      const std::string& what) {
  absl::StatusOr<SkScene> with_source = ParseSkScene(text, "x.json");
  absl::StatusOr<SkScene> with_document = ParseSkScene(text, "x.json", kDocumentOnly);
  ASSERT_TRUE(with_source.ok()) << what << ": " << with_source.status();
  ASSERT_TRUE(with_document.ok()) << what << ": " << with_document.status();
  EXPECT_TRUE(with_document->source_json.empty()) << what;
  ASSERT_NE(with_document->document, nullptr) << what;
  EXPECT_EQ(with_source->document, nullptr) << what;
  absl::StatusOr<std::string> a = WriteSkScene(*with_source, layouts);
  absl::StatusOr<std::string> b = WriteSkScene(*with_document, layouts);
  ASSERT_EQ(a.status(), b.status()) << what;
  if (!a.ok()) return;
  EXPECT_EQ(*a, *b) << what;
  EXPECT_EQ(*a, ReferenceWrite(*with_source, layouts)) << what;
}

scene::RoomLayout IdentityLayout(const scene::Room& room) {
  scene::RoomLayout layout;
  layout.room_id = room.id;
  for (const scene::Object& o : room.objects) {
    scene::ObjectLayout ol;
    ol.object_id = o.id;
    ol.transform = o.transform;
    ol.placed = true;
    ol.local_bbox = o.local_bbox.value_or(scene::Aabb3{});
    layout.objects.push_back(ol);
  }
  return layout;
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A rectangular room with a door and up to 8 objects, some of catalog models, some not.
scene::Room RandomRoom(std::mt19937_64& rng, int index) {
  scene::Room room;
  room.id = absl::StrCat("room", index);
  room.type = index % 2 == 0 ? "Bedroom" : "";
  const double w = Uniform(rng, 2, 6), d = Uniform(rng, 2, 6);
  room.shape = geometry::Polygon({{0, 0}, {w, 0}, {w, d}, {0, d}});
  room.height = Uniform(rng, 2.4, 3.2);
  scene::Opening door;
  door.id = absl::StrCat(room.id, "_door");
  door.box = {{w / 2, 0, -0.1}, {w / 2 + 0.9, 2.1, 0}};
  room.openings.push_back(door);
  const int objects = std::uniform_int_distribution<int>(0, 8)(rng);
  for (int k = 0; k < objects; ++k) {
    scene::Object o;
    o.id = absl::StrCat(room.id, "_", k);
    o.model_id = absl::StrCat("m", std::uniform_int_distribution<int>(0, 4)(rng));
    o.transform = {Uniform(rng, 0, w), 0, Uniform(rng, 0, d), Uniform(rng, -3.14, 3.14)};
    if (rng() % 2 == 0) o.scale = {Uniform(rng, 0.5, 2), 1, Uniform(rng, 0.5, 2)};
    if (rng() % 3 != 0) o.local_bbox = scene::Aabb3{{-0.4, 0, -0.3}, {0.4, 0.9, 0.3}};
    room.objects.push_back(o);
  }
  return room;
}

// Each object left out, kept where it was or moved; placed or not, grouped or not.
scene::RoomLayout RandomLayout(const scene::Room& room, std::mt19937_64& rng) {
  scene::RoomLayout layout;
  layout.room_id = room.id;
  layout.seed = rng();
  layout.stats.crowding = Uniform(rng, 0, 1);
  layout.stats.groups = static_cast<int>(rng() % 4);
  for (const scene::Object& o : room.objects) {
    if (rng() % 5 == 0) continue;
    scene::ObjectLayout ol;
    ol.object_id = o.id;
    ol.transform = o.transform;
    if (rng() % 2 == 0)
      ol.transform = {Uniform(rng, 0, 5), 0, Uniform(rng, 0, 5), Uniform(rng, -3, 3)};
    ol.placed = rng() % 4 != 0;
    ol.group_id = rng() % 3 == 0 ? -1 : static_cast<int>(rng() % 3);
    if (rng() % 2 == 0 && !room.objects.empty()) ol.parent_id = room.objects[0].id;
    ol.local_bbox = {{-Uniform(rng, 0.1, 1), 0, -0.2}, {0.5, Uniform(rng, 0.1, 2), 0.2}};
    layout.objects.push_back(ol);
  }
  return layout;
}

TEST(SkWritePathsTest, DemoHouseIsWrittenAlikeFromItsDocumentAndItsText) {
  absl::StatusOr<std::string> text = base::Env::Default()->ReadFile(kDemo);
  ASSERT_TRUE(text.ok()) << text.status();
  absl::StatusOr<SkScene> scene = ParseSkScene(*text, "x.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  std::vector<scene::RoomLayout> all;
  for (const auto& room : scene->rooms) {
    ASSERT_TRUE(room.ok()) << room.status();
    all.push_back(IdentityLayout(room->room));
    ExpectSameWrites(*text, {all.back()}, absl::StrCat("demo, room ", room->room.id));
  }
  ExpectSameWrites(*text, all, "demo, every room");
  ExpectSameWrites(*text, {}, "demo, no layouts");
}

TEST(SkWritePathsTest, OddDocumentsAreWrittenAlike) {
  // Rooms and objects without ids, a rejected room (NaN), tilted rotations, an all-zero number
  // with a big exponent, integers and extra members before and after the rooms.
  const std::string text = R"({"v": 3, "coarseWallHeight": 2.5, "rooms": [
      {"roomShape": [[0,0],[4,0],[4,3],[0,3]], "objList": [
        {"modelId": "m1", "translate": [1, 0, 1], "rotate": [3.141592653589793, 0.3, 3.141592653589793]},
        {"modelId": "m2", "translate": [2, 0, 2], "rotate": [0.1, 0.2, 0.3], "scale": [1, 2, 1]},
        {"id": 7, "modelId": "m3", "translate": [3, 0e400, 1], "orient": 1}]},
      {"id": "bad", "roomShape": [[0,0],[4,0],[4,3],[0,3]],
       "objList": [{"modelId": "m1", "translate": [1, NaN, 1]}]},
      {"id": "plain", "roomShape": [[0,0],[2,0],[2,2],[0,2]], "bbox": {"min": [0,0,0], "max": [2,2.7,2]}}],
      "tail": {"a": [1, 2.5, "s"]}})";
  absl::StatusOr<SkScene> scene = ParseSkScene(text, "x.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_TRUE(scene->rooms[0].ok()) << scene->rooms[0].status();
  scene::RoomLayout first = IdentityLayout(scene->rooms[0]->room);
  for (scene::ObjectLayout& o : first.objects) o.transform.theta += 0.5;
  const scene::RoomLayout plain = IdentityLayout(scene->rooms[2]->room);
  ExpectSameWrites(text, {first}, "first room");
  ExpectSameWrites(text, {first, plain}, "two rooms");
  ExpectSameWrites(text, {plain}, "the room with an id");
  // Errors: the same from both.
  scene::RoomLayout bad;
  bad.room_id = "bad";
  ExpectSameWrites(text, {bad}, "a layout for the rejected room");
  scene::RoomLayout nowhere;
  nowhere.room_id = "nowhere";
  ExpectSameWrites(text, {nowhere}, "a layout for no room");
  ExpectSameWrites(text, {plain, plain}, "two layouts for one room");
  scene::RoomLayout stranger = plain;
  stranger.objects.push_back({});
  stranger.objects.back().object_id = "stranger";
  ExpectSameWrites(text, {stranger}, "an object the room does not have");
}

TEST(SkWritePathsTest, RandomRoomsAreWrittenAlike) {
  std::mt19937_64 rng(20261224);
  scene::ModelCatalog catalog;
  for (int m = 0; m < 3; ++m) {
    scene::Model model;
    model.id = absl::StrCat("m", m);
    model.category = m == 0 ? "bed" : "chair";
    model.bbox = {{-0.5, 0, -0.4}, {0.5, 0.8, 0.4}};
    catalog.Add(model);
  }
  for (int doc = 0; doc < 200; ++doc) {
    const int count = 1 + static_cast<int>(rng() % 3);
    std::vector<scene::Room> rooms;
    rooms.reserve(count);
    for (int r = 0; r < count; ++r) rooms.push_back(RandomRoom(rng, r));
    std::vector<scene::RoomLayout> layouts;
    for (const scene::Room& room : rooms) {
      if (rng() % 4 != 0) layouts.push_back(RandomLayout(room, rng));
    }
    ExpectSameWrites(WriteSkDocument(rooms, catalog, "test"), layouts, absl::StrCat("doc ", doc));
  }
}

}  // namespace
}  // namespace hl::formats
