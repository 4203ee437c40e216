// Issue 4's acceptance test on priors in the reference system's format: the project's empty room
// frames (tests/data/reference/frames, made by tests/data/generate_fixtures.py) furnished with
// catalog models that have priors, laid out and checked with the design-7 metrics.
#include "core/formats/reference_priors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "core/base/env.h"
#include "core/base/random.h"
#include "core/eval/metrics.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "pipeline/batch.h"
#include "store/prior_store.h"
#include "store/reference_import.h"
#include "tests/testing/scene_builders.h"

namespace hl::layout {
namespace {

const std::string kReference = std::string(HL_TEST_DATA_DIR) + "/reference";

class ReferencePriorsTest : public ::testing::Test {
 protected:
  // Loads the catalog and the priors once. It never fails itself: a fatal failure in
  // SetUpTestSuite makes GoogleTest (and ctest) report the tests as skipped, so the reason is kept
  // and SetUp fails every test with it.
  static void SetUpTestSuite() { load_error_ = new std::string(Load()); }
  void SetUp() override { ASSERT_TRUE(load_error_->empty()) << *load_error_; }
  static std::string Load() {
    for (const char* file :
         {"/models.json", "/priors/pos-orient-3/101.json", "/priors/pos-orient-3/102.json",
          "/priors/pos-orient-3/103.json", "/frames"}) {
      if (!std::filesystem::exists(kReference + file))
        return "missing test data file " + kReference + file;
    }
    absl::StatusOr<formats::CatalogReadResult> catalog =
        formats::ReadModelCatalog(kReference + "/models.json");
    if (!catalog.ok()) return catalog.status().ToString();
    catalog_ = new scene::ModelCatalog(std::move(catalog->catalog));
    absl::StatusOr<formats::ReferencePriors> read =
        formats::ReadReferencePriors(kReference + "/priors/pos-orient-3");
    if (!read.ok()) return read.status().ToString();
    store::ImportInput input;
    for (const auto& p : read->pairwise) {
      input.pairwise.push_back(p);
      input.pairwise_files.push_back(p.dominant + ".json");
    }
    for (const auto& c : read->chains) {
      input.chains.push_back(c);
      input.chains_files.push_back(c.dominant + "-" + c.secondary + ".json");
    }
    store_ = store::NewMemoryStore().release();
    absl::StatusOr<store::ImportReport> report = store::ImportPriors(*store_, *catalog_, input, {});
    if (!report.ok()) return report.status().ToString();
    if (report->pairwise != 16u)  // 7 + 5 + 4 pairs (tests/data/generate_fixtures.py)
      return "imported " + std::to_string(report->pairwise) + " pairs, want 16";
    return "";
  }
  static void TearDownTestSuite() {
    delete store_;
    delete catalog_;
    delete load_error_;
  }

  struct Furnished {
    std::vector<eval::RoomMetrics> metrics;
    int rooms = 0;
    int lead_placed = 0;  // rooms where models[0] was placed
    int whole_group = 0;  // rooms where every model was placed in models[0]'s group
    // Per secondary k >= 1, its poses in the lead's frame in the whole-group rooms.
    std::vector<std::vector<scene::Transform>> relative;
  };

  // Every frame furnished with `models`, laid out and evaluated.
  Furnished FurnishFrames(const std::vector<std::string>& models) {
    Furnished out;
    out.relative.resize(models.size());
    absl::StatusOr<std::vector<std::string>> files =
        base::ListJsonInputs(*base::Env::Default(), kReference + "/frames");
    EXPECT_TRUE(files.ok()) << files.status();
    if (!files.ok()) return out;
    for (const std::string& path : *files) {
      absl::StatusOr<formats::SkScene> scene = formats::ReadSkFile(path);
      EXPECT_TRUE(scene.ok()) << scene.status();
      if (!scene.ok()) continue;
      for (const auto& room_or : scene->rooms) {
        EXPECT_TRUE(room_or.ok()) << room_or.status();
        if (!room_or.ok()) continue;
        scene::Room room = room_or->room;
        for (size_t k = 0; k < models.size(); ++k) {
          room.objects.push_back(
              ::hl::testing::MakeObject(room.id + "_" + std::to_string(k), models[k]));
        }
        absl::StatusOr<scene::RoomLayout> layout =
            LayoutRoomInProcess(room, *store_, store_, LayoutOptions{}, priors::HyperOptions{},
                                base::SeedFor(3, room.id, 0));
        EXPECT_TRUE(layout.ok()) << layout.status();
        if (!layout.ok()) continue;
        ++out.rooms;
        const scene::ObjectLayout& lead = layout->objects[0];
        out.lead_placed += lead.placed ? 1 : 0;
        bool whole = lead.placed;
        for (size_t k = 1; k < layout->objects.size(); ++k) {
          whole =
              whole && layout->objects[k].placed && layout->objects[k].parent_id == lead.object_id;
        }
        if (whole) {
          ++out.whole_group;
          for (size_t k = 1; k < layout->objects.size(); ++k)
            out.relative[k].push_back(
                scene::Relative(lead.transform, layout->objects[k].transform));
        }
        out.metrics.push_back(eval::EvaluateRoom(room, *layout, catalog_));
      }
    }
    return out;
  }

  static scene::ModelCatalog* catalog_;
  static store::PriorStore* store_;
  static std::string* load_error_;
};

scene::ModelCatalog* ReferencePriorsTest::catalog_ = nullptr;
store::PriorStore* ReferencePriorsTest::store_ = nullptr;
std::string* ReferencePriorsTest::load_error_ = nullptr;

void ExpectPlausible(const std::vector<eval::RoomMetrics>& metrics) {
  for (const eval::RoomMetrics& m : metrics) {
    EXPECT_EQ(m.oob, 0) << m.room_id;
    EXPECT_EQ(m.col_between_groups, 0) << m.room_id;
    EXPECT_EQ(m.doors_blocked, 0) << m.room_id;
  }
}

// Share of `poses` within `tolerance` of z = `z` (in the lead's frame) and of yaw `theta`.
double ShareNear(const std::vector<scene::Transform>& poses, double z0, double z1, double theta) {
  int near = 0;
  for (const scene::Transform& t : poses) {
    if (t.z >= z0 && t.z <= z1 && std::abs(geometry::WrapAngle(t.theta - theta)) < 0.35) ++near;
  }
  return poses.empty() ? 0 : static_cast<double>(near) / poses.size();
}

TEST_F(ReferencePriorsTest, DeskWithChairComputerAndLamp) {
  const Furnished f = FurnishFrames({"101", "111", "113", "115"});
  ASSERT_EQ(f.rooms, 100);
  ExpectPlausible(f.metrics);
  std::printf("desk 101 group placed in %d of %d frames, whole (chair, computer, lamp) in %d\n",
              f.lead_placed, f.rooms, f.whole_group);
  const double chair_in_front = ShareNear(f.relative[1], 0.45, 0.8, geometry::kPi);
  std::printf("chair in front of the desk facing it in %.0f %% of whole groups\n",
              100 * chair_in_front);
  EXPECT_GE(f.lead_placed, 95);  // the desk group fits nearly every frame
  EXPECT_GE(f.whole_group, 90);
  EXPECT_GE(chair_in_front, 0.8);  // the priors' main clusters, not their noise
}

TEST_F(ReferencePriorsTest, TvStandWithTelevisionAndSofa) {
  const Furnished f = FurnishFrames({"103", "121", "123"});
  ASSERT_EQ(f.rooms, 100);
  ExpectPlausible(f.metrics);
  std::printf("tv stand 103 group placed in %d of %d frames, whole (TV, sofa) in %d\n",
              f.lead_placed, f.rooms, f.whole_group);
  const double sofa_facing = ShareNear(f.relative[2], 2.4, 3.6, geometry::kPi);
  std::printf("sofa 2.4-3.6 m in front facing the stand in %.0f %% of whole groups\n",
              100 * sofa_facing);
  // The group is 4 m deep: it fits along the long side of all but the smallest frames.
  EXPECT_GE(f.lead_placed, 85);
  EXPECT_GE(f.whole_group, 80);
  EXPECT_GE(sofa_facing, 0.8);
}

}  // namespace
}  // namespace hl::layout
