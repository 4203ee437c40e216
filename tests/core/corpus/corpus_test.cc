#include "core/corpus/corpus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/formats/sk_format.h"
#include "core/geometry/geometry.h"
#include "tests/testing/test_data.h"

namespace hl::corpus {
namespace {

namespace fs = std::filesystem;
using geometry::Obb;
using geometry::Vec2;
using ::hl::testing::ReadFile;
using scene::Tier;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("hl_corpus_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

bool IsSeat(const std::string& c) {
  return c == "dining_chair" || c == "office_chair" || c == "dressing_stool" || c == "bar_stool";
}
bool IsTable(const std::string& c) {
  return c == "dining_table" || c == "desk" || c == "dressing_table" || c == "kitchen_table";
}

// The clearance in front of a door, computed independently of the generator: the door's span on
// its nearest wall, as deep into the room as the door is wide.
Obb DoorClearance(const scene::Room& room, const scene::Opening& door) {
  const geometry::Aabb2 box{{door.box.min.x, door.box.min.z}, {door.box.max.x, door.box.max.z}};
  const Vec2 c = box.Center();
  size_t best = 0;
  double best_d = 1e9;
  for (size_t i = 0; i < room.shape.size(); ++i) {
    const double d = geometry::DistanceToSegment(c, room.shape.EdgeStart(i), room.shape.EdgeEnd(i));
    if (d < best_d) best_d = d, best = i;
  }
  const Vec2 a = room.shape.EdgeStart(best);
  const Vec2 dir =
      (room.shape.EdgeEnd(best) - a) * (1.0 / geometry::Distance(a, room.shape.EdgeEnd(best)));
  const Vec2 n = room.shape.InwardNormal(best);
  double s0 = 1e9, s1 = -1e9;
  for (Vec2 p : {box.min, box.max, Vec2{box.min.x, box.max.z}, Vec2{box.max.x, box.min.z}}) {
    s0 = std::min(s0, geometry::Dot(p - a, dir));
    s1 = std::max(s1, geometry::Dot(p - a, dir));
  }
  const double width = s1 - s0;
  return Obb{a + dir * ((s0 + s1) / 2) + n * (width / 2),
             {width / 2, width / 2 - 1e-3},
             std::atan2(-dir.z, dir.x)};
}

class CorpusTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { corpus_ = new Corpus(GenerateCorpus({.rooms = 1000, .seed = 1})); }
  static void TearDownTestSuite() { delete corpus_; }
  static const Corpus& corpus() { return *corpus_; }
  static Corpus* corpus_;
};
Corpus* CorpusTest::corpus_ = nullptr;

TEST_F(CorpusTest, CatalogMeetsTheAcceptanceBar) {
  const scene::ModelCatalog& catalog = corpus().catalog;
  EXPECT_GE(catalog.size(), 150u);
  std::set<std::string> categories;
  std::set<Tier> tiers;
  int dominant = 0;
  for (const std::string& id : catalog.SortedIds()) {
    const scene::Model& m = *catalog.Find(id);
    categories.insert(m.category);
    tiers.insert(m.tier);
    dominant += m.dominant;
    const scene::Vec3 size = m.bbox.Size();
    EXPECT_GT(size.x, 0.1) << id;
    EXPECT_LT(size.x, 3.1) << id;
    EXPECT_LT(size.y, 2.4) << id;
  }
  EXPECT_GE(categories.size(), 25u);
  EXPECT_EQ(tiers.size(), 4u);  // rug, floor, surface, wall
  EXPECT_GT(dominant, 20);
  // Real-world sizes: a double bed is about 2 m long, a dining chair under a metre tall.
  const scene::Model* bed = catalog.Find("double_bed_01");
  ASSERT_NE(bed, nullptr);
  EXPECT_NEAR(bed->bbox.Size().z, 2.1, 0.15);
  EXPECT_LT(catalog.Find("dining_chair_01")->bbox.Size().y, 1.0);
}

TEST_F(CorpusTest, RoomsMeetTheAcceptanceBar) {
  std::map<std::string, int> per_type;
  size_t objects = 0, l_shaped = 0, windows = 0;
  for (const scene::Room& room : corpus().rooms) {
    ASSERT_TRUE(scene::ValidateRoom(room).ok()) << scene::ValidateRoom(room);
    ++per_type[room.type];
    objects += room.objects.size();
    l_shaped += room.shape.size() == 6;
    int doors = 0;
    for (const scene::Opening& o : room.openings) {
      doors += o.kind == scene::OpeningKind::kDoor;
      windows += o.kind == scene::OpeningKind::kWindow;
    }
    EXPECT_GE(doors, 1) << room.id;
  }
  EXPECT_EQ(corpus().rooms.size(), 1000u);
  EXPECT_EQ(per_type.size(), 6u);
  for (const std::string& type : CorpusRoomTypes()) EXPECT_GE(per_type[type], 80) << type;
  EXPECT_GE(l_shaped, 150u);
  EXPECT_GE(windows, 1000u);
  EXPECT_GE(static_cast<double>(objects) / corpus().rooms.size(), 5.0);
}

TEST_F(CorpusTest, AlmostEveryRoomHasItsMainGroup) {
  const std::map<std::string, std::set<std::string>> main = {
      {"Bedroom", {"double_bed", "single_bed"}}, {"LivingRoom", {"sofa"}},
      {"DiningRoom", {"dining_table"}},          {"Study", {"desk"}},
      {"Kitchen", {"kitchen_cabinet"}},          {"Bathroom", {"bathroom_vanity"}}};
  std::map<std::string, int> rooms, with_main;
  for (const scene::Room& room : corpus().rooms) {
    ++rooms[room.type];
    for (const scene::Object& o : room.objects) {
      if (main.at(room.type).contains(corpus().catalog.Find(o.model_id)->category)) {
        ++with_main[room.type];
        break;
      }
    }
  }
  for (const auto& [type, n] : rooms) EXPECT_GE(with_main[type], 0.95 * n) << type;
}

TEST_F(CorpusTest, GroundTruthIsPlausible) {
  const scene::ModelCatalog& catalog = corpus().catalog;
  int checked = 0;
  for (const scene::Room& room : corpus().rooms) {
    struct Item {
      const scene::Object* object;
      const scene::Model* model;
      Obb box;
    };
    std::vector<Item> items;
    for (const scene::Object& o : room.objects) {
      const scene::Model* m = catalog.Find(o.model_id);
      ASSERT_NE(m, nullptr) << o.model_id;
      items.push_back({&o, m, scene::Footprint(m->bbox, o.scale, o.transform)});
    }
    for (size_t i = 0; i < items.size(); ++i) {
      const Item& a = items[i];
      const std::string where = room.id + " " + a.object->id + " (" + a.model->id + ")";
      if (a.model->tier != Tier::kSurface) {
        EXPECT_TRUE(geometry::Contains(room.shape, a.box, 1e-6)) << where << " leaves the room";
      } else {
        // Stands on a floor piece: inside its footprint, at its top.
        bool supported = false;
        for (const Item& s : items) {
          if (s.model->tier != Tier::kFloor) continue;
          const auto corners = s.box.Corners();
          if (std::abs(s.object->transform.y + s.model->bbox.max.y - a.object->transform.y) <
                  1e-3 &&
              geometry::Contains(geometry::Polygon({corners.begin(), corners.end()}), a.box,
                                 1e-6)) {
            supported = true;
          }
        }
        EXPECT_TRUE(supported) << where << " floats";
      }
      if (a.model->tier == Tier::kFloor || a.model->tier == Tier::kRug) {
        for (const scene::Opening& door : room.openings) {
          if (door.kind != scene::OpeningKind::kDoor) continue;
          EXPECT_LT(geometry::OverlapArea(a.box, DoorClearance(room, door)), 1e-4)
              << where << " blocks " << door.id;
        }
      }
      for (size_t j = i + 1; j < items.size(); ++j) {
        const Item& b = items[j];
        if (a.model->tier != b.model->tier || a.model->tier == Tier::kWall) continue;
        const bool tucked = a.model->tier == Tier::kFloor &&
                            ((IsSeat(a.model->category) && IsTable(b.model->category)) ||
                             (IsTable(a.model->category) && IsSeat(b.model->category)));
        if (tucked) continue;
        EXPECT_LT(geometry::OverlapArea(a.box, b.box), 1e-4)
            << where << " overlaps " << b.object->id << " (" << b.model->id << ")";
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST_F(CorpusTest, DominantSecondaryPairsRecurOften) {
  // (dominant model, secondary model) pairs within 3 m, as the learner counts them.
  std::map<std::pair<std::string, std::string>, int> pairs;
  for (const scene::Room& room : corpus().rooms) {
    for (const scene::Object& a : room.objects) {
      if (!corpus().catalog.Find(a.model_id)->dominant) continue;
      for (const scene::Object& b : room.objects) {
        if (&a == &b) continue;
        if (std::hypot(a.transform.x - b.transform.x, a.transform.z - b.transform.z) <= 3.0) {
          ++pairs[{a.model_id, b.model_id}];
        }
      }
    }
  }
  int supported = 0, dozens = 0;
  for (const auto& [pair, count] : pairs) {
    supported += count >= 5;
    dozens += count >= 24;
  }
  EXPECT_GE(supported, 0.8 * pairs.size());
  EXPECT_GE(dozens, 100);
}

TEST_F(CorpusTest, SecondariesFollowRulesWithNoise) {
  // Nightstands beside a bed: relative lateral offset is consistent per style but noisy.
  std::map<std::string, std::vector<double>> offsets;
  for (const scene::Room& room : corpus().rooms) {
    for (const scene::Object& bed : room.objects) {
      if (corpus().catalog.Find(bed.model_id)->category != "double_bed") continue;
      for (const scene::Object& ns : room.objects) {
        if (corpus().catalog.Find(ns.model_id)->category != "nightstand") continue;
        const scene::Transform rel = scene::Relative(bed.transform, ns.transform);
        offsets[bed.model_id + "/" + ns.model_id].push_back(std::abs(rel.x));
      }
    }
  }
  ASSERT_FALSE(offsets.empty());
  for (const auto& [pair, xs] : offsets) {
    if (xs.size() < 10) continue;
    std::vector<double> sorted = xs;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    int close = 0;
    for (double x : xs) close += std::abs(x - median) < 0.08;
    EXPECT_GE(close, 0.85 * xs.size()) << pair;               // the rule holds
    EXPECT_GT(sorted.back() - sorted.front(), 0.01) << pair;  // but not exactly
  }
}

TEST(CorpusDeterminismTest, SameSeedSameBytesOtherSeedDiffers) {
  const Corpus a = GenerateCorpus({.rooms = 200, .seed = 7});
  const Corpus b = GenerateCorpus({.rooms = 200, .seed = 7});
  const Corpus c = GenerateCorpus({.rooms = 200, .seed = 8});
  const fs::path da = TempDir("a"), db = TempDir("b"), dc = TempDir("c");
  ASSERT_TRUE(WriteCorpus(a, da.string()).ok());
  ASSERT_TRUE(WriteCorpus(b, db.string()).ok());
  ASSERT_TRUE(WriteCorpus(c, dc.string()).ok());
  EXPECT_EQ(ReadFile(da / "models.json"), ReadFile(db / "models.json"));
  int differs = 0;
  for (const scene::Room& room : a.rooms) {
    const std::string name = room.id + ".json";
    EXPECT_EQ(ReadFile(da / "rooms" / name), ReadFile(db / "rooms" / name)) << name;
    differs += !fs::exists(dc / "rooms" / name) ||
               ReadFile(da / "rooms" / name) != ReadFile(dc / "rooms" / name);
  }
  EXPECT_GT(differs, 190);
  fs::remove_all(da);
  fs::remove_all(db);
  fs::remove_all(dc);
}

TEST(CorpusIoTest, ReadsBackWhatWasWritten) {
  const Corpus written = GenerateCorpus({.rooms = 60, .seed = 3});
  const fs::path dir = TempDir("io");
  // A stale room file from an earlier corpus is removed by WriteCorpus.
  fs::create_directories(dir / "rooms");
  std::ofstream(dir / "rooms" / "zz-stale.json") << "{}";
  ASSERT_TRUE(WriteCorpus(written, dir.string()).ok());
  absl::StatusOr<Corpus> read = ReadCorpus(dir.string());
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_TRUE(read->errors.empty()) << read->errors.front();
  EXPECT_EQ(read->catalog.SortedIds(), written.catalog.SortedIds());
  for (const std::string& id : written.catalog.SortedIds()) {
    const scene::Model& m = *written.catalog.Find(id);
    const scene::Model& r = *read->catalog.Find(id);
    EXPECT_EQ(m.bbox, r.bbox);
    EXPECT_EQ(m.tier, r.tier);
    EXPECT_EQ(m.dominant, r.dominant);
    EXPECT_EQ(m.category, r.category);
  }
  ASSERT_EQ(read->rooms.size(), written.rooms.size());
  for (size_t i = 0; i < written.rooms.size(); ++i) {
    const scene::Room& w = written.rooms[i];
    const scene::Room& r = read->rooms[i];
    EXPECT_EQ(w.id, r.id);
    EXPECT_EQ(w.type, r.type);
    EXPECT_EQ(w.shape.vertices(), r.shape.vertices());
    EXPECT_DOUBLE_EQ(w.height, r.height);
    ASSERT_EQ(w.openings.size(), r.openings.size());
    for (size_t k = 0; k < w.openings.size(); ++k) EXPECT_EQ(w.openings[k].box, r.openings[k].box);
    ASSERT_EQ(w.objects.size(), r.objects.size());
    for (size_t k = 0; k < w.objects.size(); ++k) {
      EXPECT_EQ(w.objects[k].id, r.objects[k].id);
      EXPECT_EQ(w.objects[k].model_id, r.objects[k].model_id);
      EXPECT_EQ(w.objects[k].transform, r.objects[k].transform);
      ASSERT_TRUE(r.objects[k].local_bbox.has_value());
      EXPECT_NEAR(r.objects[k].local_bbox->max.x, w.objects[k].local_bbox->max.x, 1e-6);
      EXPECT_NEAR(r.objects[k].local_bbox->min.z, w.objects[k].local_bbox->min.z, 1e-6);
    }
  }
  fs::remove_all(dir);
}

// --format jsonl: DIR/rooms.jsonl holds the same documents, one per line in room order; writing it
// over a folder corpus removes the room files, and ReadCorpus reads the same rooms back.
TEST(CorpusIoTest, JsonLinesHoldTheSameRoomsOnePerLine) {
  const Corpus written = GenerateCorpus({.rooms = 12, .seed = 5});
  const fs::path dir = TempDir("jsonl");
  ASSERT_TRUE(WriteCorpus(written, dir.string()).ok());
  const std::string first_file =
      ReadFile((dir / "rooms" / (written.rooms[0].id + ".json")).string());
  ASSERT_TRUE(
      WriteCorpus(written, dir.string(), base::Env::Default(), formats::SkRoomsFormat::kJsonLines)
          .ok());
  EXPECT_TRUE(fs::is_empty(dir / "rooms"));
  const std::string lines = ReadFile((dir / "rooms.jsonl").string());
  EXPECT_EQ(static_cast<size_t>(std::count(lines.begin(), lines.end(), '\n')),
            written.rooms.size());
  EXPECT_EQ(lines.substr(0, lines.find('\n') + 1), first_file);
  absl::StatusOr<Corpus> read = ReadCorpus(dir.string());
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_TRUE(read->errors.empty()) << read->errors.front();
  ASSERT_EQ(read->rooms.size(), written.rooms.size());
  for (size_t i = 0; i < written.rooms.size(); ++i)
    EXPECT_EQ(read->rooms[i].id, written.rooms[i].id);
  // Back to files: rooms.jsonl goes.
  ASSERT_TRUE(WriteCorpus(written, dir.string()).ok());
  EXPECT_FALSE(fs::exists(dir / "rooms.jsonl"));
  fs::remove_all(dir);
}

TEST(CorpusIoTest, MissingFolderIsNotFound) {
  EXPECT_EQ(ReadCorpus("/nonexistent/hl-corpus").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hl::corpus
