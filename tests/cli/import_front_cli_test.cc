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

// House "house-1": "Bedroom-1" is an L-shaped room (4 x 4 without the quadrant x, z > 2, two
// Floor meshes) with a door mesh, a window furniture entry, a bed, a nightstand and a wardrobe;
// "Study-2" has one furniture item (skipped); "Hall-3" has a child scaled by 10 (rejected).
// "f-nosize" has no size anywhere (a catalog error).
constexpr char kHouseL[] = R"({
  "uid": "house-1", "jobid": "j", "design_version": "1", "code_version": "1",
  "furniture": [
    {"uid": "f-bed", "jid": "bed-model", "valid": true, "bbox": [1.6, 1.0, 2.0]},
    {"uid": "f-ns", "jid": "ns-model", "valid": true, "size": [0.5, 0.55, 0.4]},
    {"uid": "f-wardrobe", "jid": "wardrobe-model", "valid": true, "bbox": [1.2, 2.1, 0.6]},
    {"uid": "f-window", "jid": "window-model", "valid": true, "bbox": [1.0, 1.2, 0.1]},
    {"uid": "f-nosize", "jid": "nosize-model", "valid": true}
  ],
  "mesh": [
    {"uid": "floor-a", "type": "Floor", "xyz": [0,0,0, 2,0,0, 4,0,0, 4,0,2, 2,0,2, 0,0,2],
     "faces": [0,1,4, 0,4,5, 1,2,3, 1,3,4]},
    {"uid": "floor-b", "type": "Floor", "xyz": [0,0,2, 1,0,2, 2,0,2, 2,0,4, 0,0,4],
     "faces": [0,1,4, 1,2,3, 1,3,4]},
    {"uid": "wall-1", "type": "WallInner", "xyz": [0,0,0, 4,0,0, 4,2.7,0], "faces": [0,1,2]},
    {"uid": "door-1", "type": "Door", "xyz": [3.9,0,0.5, 4.1,0,0.5, 4.1,2.1,1.4, 3.9,2.1,1.4],
     "faces": [0,1,2, 0,2,3]},
    {"uid": "floor-s", "type": "Floor", "xyz": [10,0,0, 13,0,0, 13,0,3, 10,0,3], "faces": [0,1,2, 0,2,3]}
  ],
  "scene": {"uid": "s", "room": [
    {"type": "Bedroom", "instanceid": "Bedroom-1", "children": [
       {"ref": "floor-a", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "floor-b", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "wall-1", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "door-1", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-bed", "instanceid": "furniture/0", "pos": [1,0,1],
        "rot": [0,0.7071067811865476,0,0.7071067811865476], "scale": [1,1,1]},
       {"ref": "f-ns", "instanceid": "furniture/1", "pos": [1.8,0,0.3], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-wardrobe", "instanceid": "furniture/2", "pos": [0.35,0,3.0],
        "rot": [0,-0.7071067811865476,0,0.7071067811865476], "scale": [1,1,1]},
       {"ref": "f-window", "instanceid": "furniture/3", "pos": [1,0.9,-0.05], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-nosize", "instanceid": "furniture/4", "pos": [1,0,1]}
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

// House "house-2": one 5 x 4 living room with a door, a sofa, a coffee table and a TV stand.
constexpr char kHouseRect[] = R"({
  "uid": "house-2",
  "furniture": [
    {"uid": "f-sofa", "jid": "sofa-model", "valid": true, "size": [2.0, 0.85, 0.9]},
    {"uid": "f-table", "jid": "table-model", "valid": true, "size": [1.1, 0.45, 0.6]},
    {"uid": "f-tv", "jid": "tv-model", "valid": true, "size": [1.6, 0.5, 0.45]}
  ],
  "mesh": [
    {"uid": "floor", "type": "Floor", "xyz": [0,0,0, 5,0,0, 5,0,4, 0,0,4], "faces": [0,1,2, 0,2,3]},
    {"uid": "ceiling", "type": "Ceiling", "xyz": [0,2.8,0, 5,2.8,0, 5,2.8,4], "faces": [0,1,2]},
    {"uid": "door", "type": "Door", "xyz": [0,0,1, 0.1,0,1, 0.1,2.0,1.9, 0,2.0,1.9], "faces": [0,1,2, 0,2,3]}
  ],
  "scene": {"room": [
    {"type": "LivingRoom", "instanceid": "LivingRoom-7", "children": [
       {"ref": "floor", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "ceiling", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "door", "pos": [0,0,0], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-sofa", "instanceid": "furniture/0", "pos": [2.5,0,3.4], "rot": [0,1,0,0], "scale": [1,1,1]},
       {"ref": "f-table", "instanceid": "furniture/1", "pos": [2.5,0,2.2], "rot": [0,0,0,1], "scale": [1,1,1]},
       {"ref": "f-tv", "instanceid": "furniture/2", "pos": [2.5,0,0.3], "rot": [0,0,0,1], "scale": [1,1,1]}
     ]}
  ]}
})";

constexpr char kModelInfo[] = R"([
  {"model_id": "bed-model", "super-category": "Bed", "category": "King-size Bed"},
  {"model_id": "ns-model", "super-category": "Cabinet/Shelf/Desk", "category": "Nightstand"},
  {"model_id": "wardrobe-model", "super-category": "Cabinet/Shelf/Desk", "category": "Wardrobe"},
  {"model_id": "window-model", "super-category": "Others", "category": "Window"},
  {"model_id": "sofa-model", "super-category": "Sofa", "category": "Three-seat Sofa"},
  {"model_id": "table-model", "super-category": "Table", "category": "Coffee Table"},
  {"model_id": "tv-model", "super-category": "Cabinet/Shelf/Desk", "category": "TV Stand"}
])";

class ImportFrontCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir(std::string("import_") +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    houses_ = dir_ / "houses";
    fs::create_directories(houses_);
    WriteFile(houses_ / "a-house.json", kHouseL);
    WriteFile(houses_ / "b-house.json", kHouseRect);
    WriteFile(dir_ / "model_info.json", kModelInfo);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult Run(const std::string& args) { return RunHyperlayout(args, dir_); }

  fs::path dir_, houses_;
};

TEST_F(ImportFrontCliTest, HousesBecomeSkRoomsAndACatalog) {
  WriteFile(houses_ / "c-truncated.json", std::string(kHouseRect).substr(0, 200));
  const fs::path out = dir_ / "front";
  fs::create_directories(out / "rooms");
  WriteFile(out / "rooms/c-truncated.json", kHouseRect);  // from an earlier import: removed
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
