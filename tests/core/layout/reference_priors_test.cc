// Issue 4's acceptance test with the reference system's real priors: its empty room frames
// furnished with reference models that have priors, laid out and checked with the design-7 metrics.
#include "core/formats/reference_priors.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "core/base/random.h"
#include "core/eval/metrics.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "core/layout/batch.h"
#include "store/prior_store.h"
#include "store/reference_import.h"

namespace hl::layout {
namespace {

const std::string kReference = std::string(HL_SHARED_DIR) + "/data/reference";

class ReferencePriorsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<formats::CatalogReadResult> catalog =
        formats::ReadModelCatalog(kReference + "/models.json");
    ASSERT_TRUE(catalog.ok()) << catalog.status();
    catalog_ = new scene::ModelCatalog(std::move(catalog->catalog));
    absl::StatusOr<formats::ReferencePriors> read =
        formats::ReadReferencePriors(kReference + "/priors/pos-orient-3");
    ASSERT_TRUE(read.ok()) << read.status();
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
    ASSERT_TRUE(report.ok()) << report.status();
    ASSERT_GT(report->pairwise, 10u);
    ready_ = true;
  }
  // A failed SetUpTestSuite makes GoogleTest report the tests as skipped; make them fail instead.
  void SetUp() override {
    ASSERT_TRUE(ready_) << "reference priors did not load from " << kReference;
  }
  static void TearDownTestSuite() {
    delete store_;
    delete catalog_;
  }

  // Every frame furnished with `models`; returns the metrics and counts placements of `models[0]`.
  std::vector<eval::RoomMetrics> FurnishFrames(const std::vector<std::string>& models, int& rooms,
                                               int& lead_placed) {
    std::vector<eval::RoomMetrics> metrics;
    absl::StatusOr<std::vector<std::string>> files = ListSkInputs(kReference + "/frames");
    EXPECT_TRUE(files.ok()) << files.status();
    rooms = lead_placed = 0;
    for (const std::string& path : *files) {
      absl::StatusOr<formats::SkScene> scene = formats::ReadSkFile(path);
      EXPECT_TRUE(scene.ok()) << scene.status();
      if (!scene.ok()) continue;
      for (const auto& room_or : scene->rooms) {
        EXPECT_TRUE(room_or.ok()) << room_or.status();
        if (!room_or.ok()) continue;
        scene::Room room = room_or->room;
        for (size_t k = 0; k < models.size(); ++k) {
          scene::Object o;
          o.id = room.id + "_" + std::to_string(k);
          o.model_id = models[k];
          room.objects.push_back(o);
        }
        absl::StatusOr<scene::RoomLayout> layout =
            LayoutRoomInProcess(room, *store_, store_, LayoutOptions{}, priors::HyperOptions{},
                                base::SeedFor(3, room.id, 0));
        EXPECT_TRUE(layout.ok()) << layout.status();
        if (!layout.ok()) continue;
        ++rooms;
        lead_placed += layout->objects[0].placed ? 1 : 0;
        metrics.push_back(eval::EvaluateRoom(room, *layout, catalog_));
      }
    }
    return metrics;
  }

  static scene::ModelCatalog* catalog_;
  static store::PriorStore* store_;
  static bool ready_;
};

scene::ModelCatalog* ReferencePriorsTest::catalog_ = nullptr;
store::PriorStore* ReferencePriorsTest::store_ = nullptr;
bool ReferencePriorsTest::ready_ = false;

void ExpectPlausible(const std::vector<eval::RoomMetrics>& metrics) {
  for (const eval::RoomMetrics& m : metrics) {
    EXPECT_EQ(m.oob, 0) << m.room_id;
    EXPECT_EQ(m.col_between_groups, 0) << m.room_id;
    EXPECT_EQ(m.doors_blocked, 0) << m.room_id;
  }
}

TEST_F(ReferencePriorsTest, DeskWithChairComputerAndLamp) {
  int rooms = 0, placed = 0;
  const auto metrics = FurnishFrames({"107", "335", "189", "419"}, rooms, placed);
  ASSERT_EQ(rooms, 100);
  ExpectPlausible(metrics);
  std::printf("desk 107 group placed in %d of %d frames\n", placed, rooms);
  EXPECT_GE(placed, 95);  // the desk group fits nearly every frame
}

TEST_F(ReferencePriorsTest, TvStandWithTelevisionAndSofa) {
  int rooms = 0, placed = 0;
  const auto metrics = FurnishFrames({"117", "112", "167"}, rooms, placed);
  ASSERT_EQ(rooms, 100);
  ExpectPlausible(metrics);
  std::printf("tv stand 117 group placed in %d of %d frames\n", placed, rooms);
  EXPECT_GE(placed, 50);
}

}  // namespace
}  // namespace hl::layout
