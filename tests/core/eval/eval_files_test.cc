#include "core/eval/eval_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/formats/sk_format.h"
#include "tests/testing/scene_builders.h"

namespace hl::eval {
namespace {

namespace fs = std::filesystem;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using ::testing::HasSubstr;

TEST(EvalFilesTest, ReadsLayoutFieldsBackAndEvaluatesAgainstTheInput) {
  scene::ModelCatalog catalog;
  catalog.Add(MakeModel("box", "cabinet", {1, 1, 1}));
  scene::Room room = RectRoom("r1", 4, 4);
  for (const char* id : {"a", "b", "c"}) room.objects.push_back(MakeObject(id, "box"));
  scene::RoomLayout layout;
  layout.room_id = "r1";
  const scene::Aabb3 box = catalog.Find("box")->bbox;
  layout.objects = {{"a", {1, 0, 1, 0}, true, 0, "", box},
                    {"b", {1.4, 0, 1.2, 0}, true, 0, "a", box},  // overlaps its parent
                    {"c", {3.9, 0, 3, 0}, false, 1, "", box}};

  const fs::path dir =
      fs::temp_directory_path() / ("hl_eval_files_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "out" / "layouts");
  const std::string input = formats::WriteSkDocument({room}, catalog, "test");
  { std::ofstream(dir / "in.json") << input; }
  absl::StatusOr<formats::SkScene> scene = formats::ParseSkScene(input, "in.json");
  ASSERT_TRUE(scene.ok()) << scene.status();
  absl::StatusOr<std::string> written = formats::WriteSkScene(*scene, {layout});
  ASSERT_TRUE(written.ok()) << written.status();
  { std::ofstream(dir / "out" / "layouts" / "in.json") << *written; }

  absl::StatusOr<std::vector<scene::RoomLayout>> parsed = ParseSkLayouts(*written, "in.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 1u);
  const auto& objects = (*parsed)[0].objects;
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_TRUE(objects[1].placed);
  EXPECT_EQ(objects[1].parent_id, "a");
  EXPECT_EQ(objects[1].group_id, 0);
  EXPECT_FALSE(objects[2].placed);
  EXPECT_NEAR(objects[1].transform.x, 1.4, 1e-12);

  absl::StatusOr<EvalReport> report =
      EvaluateFiles((dir / "in.json").string(), (dir / "out").string(), &catalog);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->rooms.size(), 1u);
  EXPECT_TRUE(report->errors.empty());
  EXPECT_EQ(report->rooms[0].placed, 2);
  EXPECT_EQ(report->rooms[0].col_parent_child, 1);
  EXPECT_THAT(ReportJson(*report), HasSubstr("\"col_parent_child\":1"));
  EXPECT_THAT(ReportText(*report), HasSubstr("total: rooms 1"));

  // The same document as line 2 of a .jsonl file (after an empty line), its layout where `layout`
  // writes a line's: the same metrics.
  std::string line = input;
  while (!line.empty() && line.back() == '\n') line.pop_back();
  { std::ofstream(dir / "rooms.jsonl") << "\n" << line << "\n"; }
  { std::ofstream(dir / "out" / "layouts" / "rooms.jsonl.line2.json") << *written; }
  absl::StatusOr<EvalReport> lines =
      EvaluateFiles((dir / "rooms.jsonl").string(), (dir / "out").string(), &catalog);
  ASSERT_TRUE(lines.ok()) << lines.status();
  EXPECT_TRUE(lines->errors.empty()) << lines->errors[0];
  EXPECT_EQ(ReportJson(*lines), ReportJson(*report));
  fs::remove_all(dir);
}

// A ground-truth scene (no placed flags: every object stands where the data put it) is evaluated
// as a layout with everything placed, not as one with nothing placed.
TEST(EvalFilesTest, AGroundTruthSceneWithoutFlagsHasEveryObjectPlaced) {
  scene::ModelCatalog catalog;
  catalog.Add(MakeModel("box", "cabinet", {1, 1, 1}));
  scene::Room room = RectRoom("gt", 4, 4);
  for (const auto& [id, x] : {std::pair{"a", 1.0}, std::pair{"b", 3.0}}) {
    room.objects.push_back(MakeObject(id, "box", x, 2));
  }
  const std::string scene = formats::WriteSkDocument({room}, catalog, "test");
  ASSERT_EQ(scene.find("\"placed\""), std::string::npos);
  absl::StatusOr<std::vector<scene::RoomLayout>> parsed = ParseSkLayouts(scene, "gt.json");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 1u);
  for (const scene::ObjectLayout& o : (*parsed)[0].objects) EXPECT_TRUE(o.placed) << o.object_id;
}

TEST(EvalFilesTest, MissingInputIsNotFound) {
  EXPECT_EQ(EvaluateFiles("/nonexistent/in.json", "/nonexistent/out", nullptr).status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hl::eval
