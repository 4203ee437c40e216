// `hyperlayout import-front` on small 3D-FRONT houses the test writes: SK-format rooms and a
// catalog that the formats readers and `learn` / `layout` accept, with bad input reported.
#include <filesystem>
#include <string>

#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

class ImportFrontCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir(std::string("import_") +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    houses_ = dir_ / "houses";
    fs::create_directories(houses_);
    WriteFile(houses_ / "a-house.json", ReadTestData("front/house_l.json"));
    WriteFile(houses_ / "b-house.json", house_rect_);
    WriteFile(dir_ / "model_info.json", ReadTestData("front/model_info.json"));
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult Run(const std::string& args) { return RunHyperlayout(args, dir_); }

  fs::path dir_, houses_;
  const std::string house_rect_ = ReadTestData("front/house_rect.json");
};

TEST_F(ImportFrontCliTest, HousesBecomeSkRoomsAndACatalog) {
  WriteFile(houses_ / "c-truncated.json", house_rect_.substr(0, 200));
  const fs::path out = dir_ / "front";
  fs::create_directories(out / "rooms");
  WriteFile(out / "rooms/c-truncated.json", house_rect_);  // from an earlier import: removed
  const RunResult run = Run("import-front --house " + houses_.string() + " --model-info " +
                            (dir_ / "model_info.json").string() + " --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.out << run.err;  // written, with rejected input
  EXPECT_THAT(run.err, AllOf(HasSubstr("room 'Hall-3'"), HasSubstr("children[1].scale")));
  EXPECT_THAT(run.err, HasSubstr("nosize-model"));
  EXPECT_THAT(run.err, HasSubstr("c-truncated.json"));
  EXPECT_THAT(run.out, AllOf(HasSubstr("room 'Study-2' skipped"), HasSubstr("1 furniture")));
  EXPECT_THAT(run.out,
              HasSubstr("3 house files, 2 written (1 failed): 2 rooms (1 rejected, 1 skipped)"));

  // One SK file per readable house, named after it; the formats reader takes them.
  EXPECT_TRUE(fs::exists(out / "rooms/a-house.json"));
  EXPECT_TRUE(fs::exists(out / "rooms/b-house.json"));
  EXPECT_FALSE(fs::exists(out / "rooms/c-truncated.json"));
  absl::StatusOr<formats::SkScene> a = formats::ReadSkFile((out / "rooms/a-house.json").string());
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->rooms.size(), 1u);
  ASSERT_TRUE(a->rooms[0].ok()) << a->rooms[0].status();
  const scene::Room& bedroom = a->rooms[0]->room;
  EXPECT_EQ(bedroom.id, "Bedroom-1");
  EXPECT_EQ(bedroom.type, "Bedroom");
  EXPECT_EQ(bedroom.shape.size(), 6u);
  EXPECT_NEAR(bedroom.shape.Area(), 12.0, 1e-6);
  EXPECT_NEAR(bedroom.height, 2.7, 1e-9);
  EXPECT_EQ(bedroom.openings.size(), 2u);  // the door mesh and the window entry
  ASSERT_EQ(bedroom.objects.size(), 3u);
  EXPECT_EQ(bedroom.objects[0].model_id, "bed-model");
  EXPECT_NEAR(bedroom.objects[0].transform.theta, 1.5707963267948966, 1e-9);
  EXPECT_NEAR(bedroom.objects[0].transform.x, 1.0, 1e-12);

  absl::StatusOr<formats::SkScene> b = formats::ReadSkFile((out / "rooms/b-house.json").string());
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->rooms.size(), 1u);
  ASSERT_TRUE(b->rooms[0].ok()) << b->rooms[0].status();
  EXPECT_EQ(b->rooms[0]->room.objects.size(), 3u);
  EXPECT_NEAR(b->rooms[0]->room.shape.Area(), 20.0, 1e-9);

  absl::StatusOr<formats::CatalogReadResult> models =
      formats::ReadModelCatalog((out / "models.json").string());
  ASSERT_TRUE(models.ok()) << models.status();
  EXPECT_TRUE(models->errors.empty());
  EXPECT_EQ(models->catalog.size(), 6u);  // the furniture of both houses; no window, no nosize
  const scene::Model* bed = models->catalog.Find("bed-model");
  ASSERT_NE(bed, nullptr);
  EXPECT_EQ(bed->category, "King-size Bed");
  EXPECT_NEAR(bed->bbox.Size().z, 2.0, 1e-12);
  EXPECT_EQ(models->catalog.Find("nosize-model"), nullptr);
}

TEST_F(ImportFrontCliTest, ConvertedFolderGoesThroughLearnAndLayout) {
  const fs::path out = dir_ / "front";
  const RunResult run =
      Run("import-front --house " + (houses_ / "b-house.json").string() + " --model-info " +
          (dir_ / "model_info.json").string() + " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("1 house files, 1 written (0 failed): 1 rooms"));
  const fs::path store = dir_ / "store";
  const RunResult learn = Run("learn --corpus " + out.string() + " --store " + store.string());
  ASSERT_EQ(learn.exit_code, 0) << learn.out << learn.err;
  const RunResult layout = Run("layout --store " + store.string() + " --in " +
                               (out / "rooms").string() + " --out " + (dir_ / "O").string());
  ASSERT_EQ(layout.exit_code, 0) << layout.out << layout.err;
  EXPECT_TRUE(fs::exists(dir_ / "O/layouts/b-house.json"));
  absl::StatusOr<formats::SkScene> laid_out =
      formats::ReadSkFile((dir_ / "O/layouts/b-house.json").string());
  ASSERT_TRUE(laid_out.ok()) << laid_out.status();
  ASSERT_TRUE(laid_out->rooms[0].ok());
  EXPECT_THAT(laid_out->source_json, HasSubstr("\"layoutStats\""));
}

// --format jsonl: one line of OUT/rooms.jsonl per written house, in house file order, each the
// document --format files writes for it; the room files of an earlier import go, and `learn
// --corpus` reads the lines.
TEST_F(ImportFrontCliTest, JsonLinesHoldOneHousePerLine) {
  const std::string model_info = " --model-info " + (dir_ / "model_info.json").string();
  const fs::path files = dir_ / "files";
  ASSERT_EQ(
      Run("import-front --house " + houses_.string() + model_info + " --out " + files.string())
          .exit_code,
      2);  // house_l has a rejected room
  const fs::path out = dir_ / "front";
  fs::create_directories(out / "rooms");
  WriteFile(out / "rooms/stale.json", house_rect_);
  const RunResult run = Run("import-front --house " + houses_.string() + model_info + " --out " +
                            out.string() + " --format jsonl");
  EXPECT_EQ(run.exit_code, 2) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("2 written"));
  EXPECT_THAT(run.out, HasSubstr("rooms.jsonl"));
  EXPECT_FALSE(fs::exists(out / "rooms/stale.json"));
  EXPECT_EQ(ReadFile(out / "rooms.jsonl"),
            ReadFile(files / "rooms/a-house.json") + ReadFile(files / "rooms/b-house.json"));
  const RunResult learn =
      Run("learn --corpus " + out.string() + " --store " + (dir_ / "store").string());
  EXPECT_EQ(learn.exit_code, 0) << learn.out << learn.err;
  const RunResult xml =
      Run("import-front --house " + houses_.string() + " --out " + out.string() + " --format xml");
  EXPECT_EQ(xml.exit_code, 2);  // a usage error
  EXPECT_THAT(xml.err, HasSubstr("--format"));
}

TEST_F(ImportFrontCliTest, MissingInputFails) {
  const RunResult run = Run("import-front --house " + (dir_ / "nothing").string() + " --out " +
                            (dir_ / "front").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr("nothing"));
  const RunResult bad_info =
      Run("import-front --house " + houses_.string() + " --model-info " +
          (houses_ / "missing_info.json").string() + " --out " + (dir_ / "front").string());
  EXPECT_EQ(bad_info.exit_code, 1);
  EXPECT_THAT(bad_info.err, HasSubstr("missing_info.json"));
  EXPECT_THAT(bad_info.out, Not(HasSubstr("written")));
}

}  // namespace
}  // namespace hl::cli_test
