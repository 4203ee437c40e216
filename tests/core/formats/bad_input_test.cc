// Every reader rejects bad input with InvalidArgument naming the file, room and field; one bad
// room or entry never stops the rest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "absl/strings/str_replace.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"

namespace hl::formats {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// Two rooms; `$BAD` is spliced into the second room's first furniture entry.
std::string TwoRooms(const std::string& bad_entry) {
  const std::string good = R"({"id": "good", "roomTypes": ["Bedroom"],
      "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]],
      "objList": [{"id": "bed", "modelId": "m1", "translate": [2, 0, 1.5], "rotate": [0, 0, 0]}]})";
  const std::string bad = R"({"id": "bad", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]],
      "objList": [{"id": "door", "coarseSemantic": "Door", "bbox": {"min": [0, 0, 1], "max": [0.1, 2, 2]}},
                  {"id": "chair", "modelId": "m2", "translate": [1, 0, 1]}, $BAD]})";
  return "{\"rooms\": [" + good + ", " + absl::StrReplaceAll(bad, {{"$BAD", bad_entry}}) + "]}";
}

void ExpectSecondRoomError(const std::string& doc, const std::string& field,
                           const std::string& what) {
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "house.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  ASSERT_EQ(scene->rooms.size(), 2u);
  ASSERT_TRUE(scene->rooms[0].ok()) << scene->rooms[0].status();
  EXPECT_EQ(scene->rooms[0]->room.objects.size(), 1u);
  ASSERT_FALSE(scene->rooms[1].ok());
  const absl::Status& s = scene->rooms[1].status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              AllOf(HasSubstr("file 'house.json'"), HasSubstr("room 'bad'"), HasSubstr(field),
                    HasSubstr(what)));
}

TEST(SkBadInputTest, TruncatedJsonNamesTheFile) {
  const std::string doc = TwoRooms(R"({"modelId": "m3", "translate": [1, 0, 2]})");
  absl::StatusOr<SkScene> scene = ParseSkScene(doc.substr(0, doc.size() / 2), "house.json");
  EXPECT_EQ(scene.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(scene.status().message()),
              AllOf(HasSubstr("house.json"), HasSubstr("invalid JSON")));
}

TEST(SkBadInputTest, DocumentMustBeAnObjectWithRooms) {
  EXPECT_THAT(std::string(ParseSkScene("[1, 2]", "a.json").status().message()),
              HasSubstr("not a JSON object"));
  EXPECT_THAT(std::string(ParseSkScene("{\"x\": 1}", "a.json").status().message()),
              HasSubstr("rooms: missing"));
}

TEST(SkBadInputTest, NanIsRejectedWithItsField) {
  ExpectSecondRoomError(TwoRooms(R"({"modelId": "m3", "translate": [1, NaN, 2]})"),
                        "objList[2].translate", "not finite");
}

TEST(SkBadInputTest, InfinityInScaleIsRejected) {
  ExpectSecondRoomError(
      TwoRooms(R"({"modelId": "m3", "translate": [1, 0, 2], "scale": [1, Infinity, 1]})"),
      "objList[2].scale", "not finite");
}

TEST(SkBadInputTest, NonNumberIsRejected) {
  ExpectSecondRoomError(TwoRooms(R"({"modelId": "m3", "translate": [1, "0", 2]})"),
                        "objList[2].translate", "not a number");
}

TEST(SkBadInputTest, MissingFieldsAreNamed) {
  ExpectSecondRoomError(TwoRooms(R"({"modelId": "m3"})"), "objList[2].translate", "missing");
  ExpectSecondRoomError(TwoRooms(R"({"translate": [1, 0, 2]})"), "objList[2].modelId", "missing");
  ExpectSecondRoomError(TwoRooms(R"({"coarseSemantic": "Window"})"), "objList[2].bbox", "missing");
}

TEST(SkBadInputTest, NegativeScaleAndInvertedBoxAreRejected) {
  ExpectSecondRoomError(
      TwoRooms(R"({"modelId": "m3", "translate": [1, 0, 2], "scale": [1, -1, 1]})"),
      "objList[2].scale", "positive");
  ExpectSecondRoomError(
      TwoRooms(
          R"({"modelId": "m3", "translate": [1, 0, 2], "bbox": {"min": [2, 0, 0], "max": [1, 1, 1]}})"),
      "objList[2].bbox", "negative size");
}

TEST(SkBadInputTest, DuplicateObjectIdIsRejected) {
  ExpectSecondRoomError(TwoRooms(R"({"id": "chair", "modelId": "m3", "translate": [1, 0, 2]})"),
                        "objects[1].id", "duplicate");
}

TEST(SkBadInputTest, SelfCrossingPolygonIsRejected) {
  const std::string doc = R"({"rooms": [
      {"id": "ok", "roomShape": [[0, 0], [3, 0], [3, 3], [0, 3]]},
      {"id": "bowtie", "roomShape": [[0, 0], [2, 2], [2, 0], [0, 2]]},
      {"id": "short", "roomShape": [[0, 0], [2, 2]]},
      {"id": "nan", "roomShape": [[0, 0], [2, NaN], [2, 2]]}]})";
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "shapes.json");
  ASSERT_TRUE(scene.ok());
  EXPECT_TRUE(scene->rooms[0].ok());
  EXPECT_THAT(std::string(scene->rooms[1].status().message()),
              AllOf(HasSubstr("file 'shapes.json': room 'bowtie': roomShape"),
                    HasSubstr("crosses itself")));
  EXPECT_THAT(std::string(scene->rooms[2].status().message()),
              HasSubstr("room 'short': roomShape"));
  EXPECT_THAT(std::string(scene->rooms[3].status().message()),
              AllOf(HasSubstr("room 'nan': roomShape[1]"), HasSubstr("not finite")));
}

TEST(SkBadInputTest, MissingRoomShapeIsNamed) {
  const std::string doc =
      R"({"rooms": [{"id": "r1"}, {"id": "r2", "roomShape": [[0,0],[1,0],[1,1]]}]})";
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "x.json");
  ASSERT_TRUE(scene.ok());
  EXPECT_EQ(std::string(scene->rooms[0].status().message()),
            "file 'x.json': room 'r1': roomShape: missing");
  EXPECT_TRUE(scene->rooms[1].ok());
}

TEST(SkBadInputTest, ClockwiseShapeIsMadeCounterClockwise) {
  absl::StatusOr<scene::Room> room =
      ParseSkRoom(R"({"id": "cw", "roomShape": [[0, 0], [0, 3], [3, 3], [3, 0]]})", "");
  ASSERT_TRUE(room.ok()) << room.status();
  EXPECT_GT(room->shape.SignedArea(), 0);
}

TEST(SkBadInputTest, SingleRoomParserNamesContext) {
  absl::StatusOr<scene::Room> room =
      ParseSkRoom(R"({"id": "r", "roomShape": [[0, 0], [1, 0], [1, 1]],
      "objList": [{"modelId": "m", "translate": [0, 0, null]}]})",
                  "request 7");
  EXPECT_THAT(std::string(room.status().message()),
              HasSubstr("request 7: room 'r': objList[0].translate"));
  EXPECT_EQ(ParseSkRoom("{\"id\": ", "request 8").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SkBadInputTest, MissingFileIsNotFound) {
  EXPECT_EQ(ReadSkFile("/nonexistent/x.json").status().code(), absl::StatusCode::kNotFound);
}

TEST(CatalogJsonTest, ReadsReferenceCatalog) {
  // The project's catalog in the reference system's format (tests/data/generate_fixtures.py).
  const std::string path = std::string(HL_TEST_DATA_DIR) + "/reference/models.json";
  ASSERT_TRUE(std::filesystem::is_regular_file(path)) << "missing test data file " << path;
  absl::StatusOr<CatalogReadResult> result = ReadModelCatalog(path);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(result->errors.empty()) << result->errors.front();
  EXPECT_EQ(result->catalog.size(), 346u);
  const scene::Model* bed = result->catalog.Find("132");
  ASSERT_NE(bed, nullptr);
  EXPECT_EQ(bed->category, "double_bed");
  EXPECT_TRUE(bed->dominant);
  EXPECT_EQ(bed->tier, scene::Tier::kFloor);
  EXPECT_NEAR(bed->bbox.max.x, 0.85, 1e-12);
  EXPECT_NEAR(bed->bbox.min.z, -1.075, 1e-12);
  EXPECT_NEAR(bed->bbox.max.y, 1.05, 1e-12);
  // Category defaults: a TV stand leads a group, a TV stands on furniture, a pendant hangs.
  ASSERT_NE(result->catalog.Find("103"), nullptr);
  EXPECT_TRUE(result->catalog.Find("103")->dominant);
  ASSERT_NE(result->catalog.Find("121"), nullptr);
  EXPECT_EQ(result->catalog.Find("121")->tier, scene::Tier::kSurface);
  ASSERT_NE(result->catalog.Find("137"), nullptr);
  EXPECT_EQ(result->catalog.Find("137")->tier, scene::Tier::kCeiling);
}

TEST(CatalogJsonTest, BadEntriesAreReportedAndSkipped) {
  const std::string text = R"({
      "a": {"category": "Bed", "bbox": {"min": [-1, 0, -1], "max": [1, 1, 1]}},
      "b": {"category": "Chair", "bbox": {"min": [-1, 0, -1], "max": [1, NaN, 1]}},
      "c": {"bbox": {"min": [-1, 0, -1], "max": [1, 1, 1]}},
      "d": {"category": "Lamp", "bbox": {"min": [-1, 0, -1], "max": [1, 1, 1]}, "tier": "sky"},
      "e": {"category": "rug", "bbox": {"min": [-1, 0, -1], "max": [1, 0.01, 1]}, "tier": "floor", "dominant": true},
      "f": {"category": "Chair", "bbox": {"min": [-1, 0], "max": [1, 1, 1]}}})";
  absl::StatusOr<CatalogReadResult> result = ParseModelCatalog(text, "models.json");
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->catalog.size(), 2u);
  ASSERT_EQ(result->errors.size(), 4u);
  EXPECT_THAT(std::string(result->errors[0].message()),
              AllOf(HasSubstr("file 'models.json': model 'b'"), HasSubstr("bbox.max"),
                    HasSubstr("not finite")));
  EXPECT_THAT(std::string(result->errors[1].message()), HasSubstr("model 'c': category: missing"));
  EXPECT_THAT(std::string(result->errors[2].message()),
              HasSubstr("model 'd': tier: unknown tier 'sky'"));
  EXPECT_THAT(std::string(result->errors[3].message()), HasSubstr("model 'f': bbox.min"));
  // Overrides win over category defaults.
  const scene::Model* e = result->catalog.Find("e");
  EXPECT_EQ(e->tier, scene::Tier::kFloor);
  EXPECT_TRUE(e->dominant);
  EXPECT_EQ(result->catalog.Find("a")->tier, scene::Tier::kFloor);
  EXPECT_EQ(ParseModelCatalog("{\"a\": ", "m.json").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CatalogJsonTest, WriteReadRoundTripIsExactAndSorted) {
  scene::ModelCatalog catalog;
  catalog.Add({"z9", "sofa", {{-1.1, 0, -0.45}, {1.1, 0.8, 0.45}}, scene::Tier::kFloor, true});
  catalog.Add({"a1", "picture", {{-0.4, 0, -0.015}, {0.4, 0.6, 0.015}}, scene::Tier::kWall, false});
  const std::string text = WriteModelCatalog(catalog);
  EXPECT_LT(text.find("\"a1\""), text.find("\"z9\""));
  absl::StatusOr<CatalogReadResult> back = ParseModelCatalog(text, "w.json");
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->errors.empty());
  EXPECT_EQ(back->catalog.Find("a1")->bbox, catalog.Find("a1")->bbox);
  EXPECT_EQ(back->catalog.Find("a1")->tier, scene::Tier::kWall);
  EXPECT_TRUE(back->catalog.Find("z9")->dominant);
  EXPECT_EQ(WriteModelCatalog(back->catalog), text);
}

// JSON nested 100,000 levels deep once crashed the readers by recursion (the parser, and the DOM
// walks that write SK files back): it is rejected with the file (or the context) named.
TEST(JsonDepthTest, DeeplyNestedJsonIsRejectedNamingTheFile) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string doc =
      absl::StrReplaceAll(TwoRooms("{\"id\": \"x\", \"extra\": $DEEP}"), {{"$DEEP", deep}});
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "deep.json");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(scene.status().message()),
              AllOf(HasSubstr("file 'deep.json'"), HasSubstr("nested deeper than 64 levels")));

  const std::string room =
      R"({"id": "r", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]], "x": )" + deep + "}";
  absl::StatusOr<scene::Room> parsed = ParseSkRoom(room, "request 7");
  ASSERT_FALSE(parsed.ok());
  EXPECT_THAT(std::string(parsed.status().message()),
              AllOf(HasSubstr("request 7"), HasSubstr("nested deeper than 64 levels")));
  EXPECT_EQ(WriteSkRoom(room, scene::RoomLayout{}).status().code(),
            absl::StatusCode::kInvalidArgument);

  absl::StatusOr<CatalogReadResult> catalog =
      ParseModelCatalog("{\"m\": " + std::string(100000, '{'), "models.json");
  ASSERT_FALSE(catalog.ok());
  EXPECT_THAT(std::string(catalog.status().message()),
              AllOf(HasSubstr("models.json"), HasSubstr("nested deeper than 64 levels")));
  // Brackets inside strings do not count.
  EXPECT_TRUE(
      ParseSkRoom(
          R"({"id": "[[[[", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]], "s": ")" + deep + "\"}",
          "")
          .ok());
}

TEST(JsonDepthTest, NestingUpToTheLimitIsReadAndWrittenBack) {
  const std::string nested = std::string(60, '[') + "1" + std::string(60, ']');
  const std::string room =
      R"({"id": "r", "roomShape": [[0, 0], [4, 0], [4, 3], [0, 3]], "x": )" + nested + "}";
  ASSERT_TRUE(ParseSkRoom(room, "").ok());
  absl::StatusOr<std::string> written = WriteSkRoom(room, scene::RoomLayout{});
  ASSERT_TRUE(written.ok()) << written.status();
  EXPECT_THAT(*written, HasSubstr(nested));
}

TEST(JsonEncodingTest, InvalidUtf8IsRejectedNamingTheFile) {
  const std::string doc = TwoRooms("{\"id\": \"\xff\xfe\", \"modelId\": \"m\"}");
  absl::StatusOr<SkScene> scene = ParseSkScene(doc, "latin1.json");
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(scene.status().message()),
              AllOf(HasSubstr("file 'latin1.json'"), HasSubstr("Invalid encoding")));
  absl::StatusOr<scene::Room> room =
      ParseSkRoom("{\"id\": \"r\xc3\x28\", \"roomShape\": [[0, 0], [4, 0], [4, 3]]}", "request 2");
  ASSERT_FALSE(room.ok());
  EXPECT_THAT(std::string(room.status().message()),
              AllOf(HasSubstr("request 2"), HasSubstr("Invalid encoding")));
  absl::StatusOr<CatalogReadResult> catalog = ParseModelCatalog(
      "{\"m\xa0\": {\"category\": \"Bed\", \"bbox\": {\"min\": [0, 0, 0], \"max\": [1, 1, 1]}}}",
      "models.json");
  ASSERT_FALSE(catalog.ok());
  EXPECT_THAT(std::string(catalog.status().message()), HasSubstr("models.json"));
  // Valid multi-byte UTF-8 is kept.
  ASSERT_TRUE(ParseSkRoom("{\"id\": \"k\xc3\xbc"
                          "che\", \"roomShape\": [[0, 0], [4, 0], [4, 3]]}",
                          "")
                  .ok());
}

// RapidJSON 1.1.0 reached clz(0) for zero digits with a large exponent (found by catalog_fuzz):
// such numbers read as (signed) zero, malformed exponents stay errors.
TEST(JsonNumberTest, ZeroWithLargeExponentIsZero) {
  absl::StatusOr<CatalogReadResult> read = ParseModelCatalog(
      R"({"m": {"category": "Bed", "bbox": {"min": [0e308, -0.000E+400, 0.000000000000000000000000000000000],)"
      R"( "max": [1, 0.0000000000000000000000000000000000000000075, 10e-1]}}})",
      "models.json");
  ASSERT_TRUE(read.ok()) << read.status();
  ASSERT_TRUE(read->errors.empty()) << read->errors.front();
  const scene::Model* m = read->catalog.Find("m");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->bbox.min.x, 0.0);
  EXPECT_EQ(m->bbox.min.y, 0.0);
  EXPECT_TRUE(std::signbit(m->bbox.min.y));
  EXPECT_EQ(m->bbox.min.z, 0.0);
  EXPECT_EQ(m->bbox.max.z, 1.0);
  EXPECT_EQ(m->bbox.max.y, 7.5e-42);
  EXPECT_FALSE(ParseModelCatalog(R"({"m": {"bbox": {"min": [0e, 0, 0]}}})", "m.json").ok());
}

// RapidJSON 1.1.0 read past its powers-of-ten table for long numbers of 10^309 and more (found by
// model_info_fuzz): they are "too big" like 1e309, naming the file; 1e308 still reads.
TEST(JsonNumberTest, HugeNumbersAreRejectedNamingTheFile) {
  const std::string huge = std::string(60, '6') + "1e308";
  absl::StatusOr<CatalogReadResult> read =
      ParseModelCatalog("{\"m\": " + huge + "}", "models.json");
  ASSERT_FALSE(read.ok());
  EXPECT_THAT(std::string(read.status().message()),
              AllOf(HasSubstr("models.json"), HasSubstr("Number too big")));
  EXPECT_FALSE(ParseSkRoom(R"({"id": "r", "roomShape": [[0, 0], [1e309, 0], [4, 3]]})", "").ok());
  absl::StatusOr<CatalogReadResult> big = ParseModelCatalog(
      R"({"m": {"category": "Bed", "bbox": {"min": [0, 0, 0], "max": [1e308, 0.001e311, 1]}}})",
      "models.json");
  ASSERT_TRUE(big.ok()) << big.status();
  ASSERT_TRUE(big->errors.empty()) << big->errors.front();
  EXPECT_EQ(big->catalog.Find("m")->bbox.max.y, 1e308);
}

}  // namespace
}  // namespace hl::formats
