// `hyperlayout corpus | learn | layout | eval` end to end: outputs of design 6, quality of design
// 7, determinism for one seed, and a bad input folder.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rapidjson/document.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"
#include "store/rocksdb_store.h"
#include "tests/cli/cli_test_helpers.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr unsigned kParseFlags =
    rapidjson::kParseFullPrecisionFlag | rapidjson::kParseNanAndInfFlag;

std::vector<std::string> JsonNames(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The layout file with the timing members of every layoutStats set to 0; all else byte for byte.
std::string WithoutTiming(const std::string& json) {
  static const std::regex kTiming(
      "\"(groupingUs|priorFetchUs|samplingUs|arrangingUs|totalUs)\":-?[0-9]+");
  return std::regex_replace(json, kTiming, "\"$1\":0");
}

// A corpus to learn from (A), one to lay out (B), the store and one layout run, shared by the
// tests of this suite (a few seconds in all).
class LayoutCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(FreshDir("layout"));
    setup_log_ = new std::string;
    const fs::path& r = *root_;
    for (const std::string& args :
         {"corpus --rooms 60 --seed 3 --out " + (r / "A").string(),
          "corpus --rooms 40 --seed 4 --out " + (r / "B").string(),
          "learn --corpus " + (r / "A").string() + " --store " + (r / "S").string(),
          "layout --store " + (r / "S").string() + " --in " + (r / "B/rooms").string() + " --out " +
              (r / "O").string() + " --seed 7"}) {
      const RunResult run = RunHyperlayout(args, r);
      if (run.exit_code != 0) {
        *setup_log_ += "`" + args + "` exited " + std::to_string(run.exit_code) + ": " + run.out +
                       run.err + "\n";
      }
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
    delete setup_log_;
  }
  void SetUp() override { ASSERT_TRUE(setup_log_->empty()) << *setup_log_; }

  static fs::path* root_;
  static std::string* setup_log_;
};

fs::path* LayoutCliTest::root_ = nullptr;
std::string* LayoutCliTest::setup_log_ = nullptr;

TEST_F(LayoutCliTest, OneLayoutFilePerInputWithPreviewsAndStats) {
  const fs::path& r = *root_;
  const std::vector<std::string> inputs = JsonNames(r / "B/rooms");
  ASSERT_EQ(inputs.size(), 40u);
  EXPECT_EQ(JsonNames(r / "O/layouts"), inputs);

  // Every input room (one per corpus file) is laid out and has its preview.
  std::set<std::string> previews;
  for (const auto& e : fs::directory_iterator(r / "O/previews")) {
    previews.insert(e.path().filename().string());
  }
  EXPECT_EQ(previews.size(), inputs.size());
  for (const std::string& name : inputs) {
    const std::string stem = fs::path(name).stem().string();
    auto it = previews.lower_bound(stem + "_");
    ASSERT_TRUE(it != previews.end() && it->rfind(stem + "_", 0) == 0) << "no preview for " << name;
    EXPECT_EQ(fs::path(*it).extension(), ".svg");
    EXPECT_THAT(ReadFile(r / "O/previews" / *it), HasSubstr("<svg"));

    rapidjson::Document doc;
    const std::string text = ReadFile(r / "O/layouts" / name);
    doc.Parse<kParseFlags>(text.c_str());
    ASSERT_FALSE(doc.HasParseError()) << name;
    ASSERT_EQ(doc["rooms"].Size(), 1u) << name;
    const rapidjson::Value& room = doc["rooms"][0];
    ASSERT_TRUE(room.HasMember("layoutStats")) << name;
    EXPECT_NE(room["layoutStats"]["seed"].GetUint64(), 0u);
    for (const auto& o : room["objList"].GetArray()) {
      const std::string semantic =
          o.HasMember("coarseSemantic") ? o["coarseSemantic"].GetString() : "";
      if (semantic == "Door" || semantic == "Window") continue;
      EXPECT_TRUE(o.HasMember("placed") && o.HasMember("groupId") && o.HasMember("parentId") &&
                  o.HasMember("localBbox"))
          << name << " " << o["id"].GetString();
    }
  }

  rapidjson::Document stats;
  const std::string stats_text = ReadFile(r / "O/stats.json");
  stats.Parse(stats_text.c_str());
  ASSERT_FALSE(stats.HasParseError()) << stats_text;
  EXPECT_EQ(stats["rooms"].GetInt(), 40);
  EXPECT_EQ(stats["rooms_failed"].GetInt(), 0);
  ASSERT_TRUE(stats["buckets"].IsArray());
  ASSERT_GT(stats["buckets"].Size(), 0u);
  int bucket_rooms = 0;
  for (const auto& b : stats["buckets"].GetArray()) {
    EXPECT_LT(b["crowding_lo"].GetDouble(), b["crowding_hi"].GetDouble());
    EXPECT_TRUE(b.HasMember("p50_ms") && b.HasMember("p99_ms"));
    bucket_rooms += b["rooms"].GetInt();
  }
  EXPECT_EQ(bucket_rooms, 40);
  EXPECT_EQ(stats["per_room"].Size(), 40u);
}

// The report: index.html with one figure per room whose preview and 3D scene exist, the page's
// scripts and styles beside it (nothing fetched from elsewhere), and per room the 3D view's data:
// the room's floor, openings and every object as a box.
TEST_F(LayoutCliTest, TheReportPageHasEveryRoomsPreviewAndThreeDimensionalScene) {
  const fs::path& r = *root_;
  const std::string index = ReadFile(r / "O/index.html");
  ASSERT_FALSE(index.empty());
  for (const char* asset :
       {"report.js", "report.css", "vendor/three.min.js", "vendor/OrbitControls.js"}) {
    EXPECT_GT(fs::file_size(r / "O" / asset), 0u) << asset;
    EXPECT_THAT(index, HasSubstr(std::string("\"") + asset + "\""));
  }
  EXPECT_GT(fs::file_size(r / "O/vendor/three.min.js"), 100000u);
  EXPECT_THAT(ReadFile(r / "O/vendor/three.min.js"), HasSubstr("WebGLRenderer"));
  EXPECT_FALSE(std::regex_search(index, std::regex("(src|href)=\"(https?:)?//")));

  static const std::regex kScene("data-scene=\"(scenes/[^\"]+)\"");
  int figures = 0;
  for (auto it = std::sregex_iterator(index.begin(), index.end(), kScene);
       it != std::sregex_iterator(); ++it, ++figures) {
    const std::string scene = ReadFile(r / "O" / (*it)[1].str());
    ASSERT_TRUE(scene.rfind("hlScene({", 0) == 0) << (*it)[1];
    rapidjson::Document doc;
    const std::string json = scene.substr(8, scene.rfind(')') - 8);
    doc.Parse(json.c_str());
    ASSERT_FALSE(doc.HasParseError()) << (*it)[1];
    EXPECT_GE(doc["floor"].Size(), 3u);
    EXPECT_GT(doc["height"].GetDouble(), 1.0);
    EXPECT_GT(doc["openings"].Size(), 0u);
    ASSERT_GT(doc["after"].Size(), 0u);
    for (const auto& o : doc["after"].GetArray()) {
      EXPECT_EQ(o["size"].Size(), 3u);
      EXPECT_GT(o["size"][1].GetDouble(), 0.0);
      EXPECT_TRUE(o["placed"].IsBool());
    }
    // Corpus rooms come furnished: the input's own layout is shown as "before".
    ASSERT_TRUE(doc.HasMember("before")) << (*it)[1];
    EXPECT_EQ(doc["before"].Size(), doc["after"].Size());
  }
  EXPECT_EQ(figures, 40);
  EXPECT_EQ(std::distance(fs::directory_iterator(r / "O/scenes"), fs::directory_iterator{}), 40);
}

// A second run into a folder that has a report is refused unless --overwrite, which replaces the
// report and leaves other files alone.
TEST_F(LayoutCliTest, ANonEmptyOutputFolderIsRefusedUnlessOverwrite) {
  const fs::path& r = *root_;
  const fs::path out = r / "O_overwrite";
  const std::string args = "layout --store " + (r / "S").string() + " --in " +
                           (r / "B/rooms").string() + " --out " + out.string() + " --no-previews";
  ASSERT_EQ(RunHyperlayout(args, r).exit_code, 0);
  WriteFile(out / "notes.txt", "mine");
  WriteFile(out / "layouts/stale.json", "{}");
  const RunResult refused = RunHyperlayout(args, r);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("'" + out.string() + "' is not empty"));
  EXPECT_TRUE(fs::exists(out / "layouts/stale.json"));

  const RunResult replaced = RunHyperlayout(args + " --overwrite", r);
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_FALSE(fs::exists(out / "layouts/stale.json"));
  EXPECT_EQ(JsonNames(out / "layouts").size(), 40u);
  EXPECT_EQ(ReadFile(out / "notes.txt"), "mine");
  EXPECT_TRUE(fs::exists(out / "index.html"));
}

TEST_F(LayoutCliTest, EvalFindsNothingOutOfBoundsAndNoCollisionBetweenGroups) {
  const fs::path& r = *root_;
  const RunResult eval = RunHyperlayout(
      "eval --in " + (r / "B/rooms").string() + " --out " + (r / "O").string() + " --json", r);
  ASSERT_EQ(eval.exit_code, 0) << eval.out << eval.err;
  rapidjson::Document doc;
  doc.Parse(eval.out.c_str());
  ASSERT_FALSE(doc.HasParseError()) << eval.out;
  const rapidjson::Value& total = doc["total"];
  EXPECT_EQ(total["rooms"].GetInt(), 40);
  EXPECT_GT(total["furniture"].GetInt(), 40 * 3);
  EXPECT_GT(total["placed"].GetDouble(), 0.5);
  EXPECT_EQ(total["oob"].GetDouble(), 0.0);
  EXPECT_EQ(total["col_scene_between_groups"].GetDouble(), 0.0);
  ASSERT_EQ(doc["rooms"].Size(), 40u);
  for (const auto& room : doc["rooms"].GetArray()) {
    EXPECT_EQ(room["oob"].GetInt(), 0) << room["room"].GetString();
    EXPECT_EQ(room["col_between_groups"].GetInt(), 0) << room["room"].GetString();
  }
  EXPECT_EQ(doc["errors"].Size(), 0u);
}

TEST_F(LayoutCliTest, SameSeedGivesTheSameLayoutFilesExceptTiming) {
  const fs::path& r = *root_;
  const fs::path again = r / "O_again";
  const RunResult run =
      RunHyperlayout("layout --store " + (r / "S").string() + " --in " + (r / "B/rooms").string() +
                         " --out " + again.string() + " --seed 7 --no-previews",
                     r);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  const std::vector<std::string> names = JsonNames(r / "O/layouts");
  ASSERT_EQ(JsonNames(again / "layouts"), names);
  int timing_seen = 0;
  for (const std::string& name : names) {
    const std::string first = ReadFile(r / "O/layouts" / name);
    const std::string second = ReadFile(again / "layouts" / name);
    EXPECT_EQ(WithoutTiming(first), WithoutTiming(second)) << name;
    timing_seen += WithoutTiming(first) != first ? 1 : 0;
  }
  EXPECT_GT(timing_seen, 0);  // the timing members were there to mask

  // A different seed moves furniture: the comparison above can fail.
  const fs::path other = r / "O_seed8";
  ASSERT_EQ(
      RunHyperlayout("layout --store " + (r / "S").string() + " --in " + (r / "B/rooms").string() +
                         " --out " + other.string() + " --seed 8 --no-previews",
                     r)
          .exit_code,
      0);
  int differ = 0;
  for (const std::string& name : names) {
    differ += WithoutTiming(ReadFile(r / "O/layouts" / name)) !=
                      WithoutTiming(ReadFile(other / "layouts" / name))
                  ? 1
                  : 0;
  }
  EXPECT_GT(differ, 0);
}

TEST_F(LayoutCliTest, BadRoomsAreNamedAndTheGoodRoomIsLaidOut) {
  const fs::path& r = *root_;
  // One file: a good room from corpus B, the same room with a self-crossing floor, and one with
  // a NaN in its last furniture item's position (corpus files list the openings first).
  const std::string good_file = JsonNames(r / "B/rooms").front();
  rapidjson::Document doc;
  const std::string text = ReadFile(r / "B/rooms" / good_file);
  doc.Parse<kParseFlags>(text.c_str());
  ASSERT_FALSE(doc.HasParseError());
  rapidjson::Value& rooms = doc["rooms"];
  auto& alloc = doc.GetAllocator();
  const std::string good_id = rooms[0]["id"].GetString();

  rapidjson::Value bowtie(rooms[0], alloc);
  bowtie["id"].SetString("bowtie", alloc);
  rapidjson::Value shape(rapidjson::kArrayType);
  for (const auto& [x, z] :
       std::vector<std::pair<double, double>>{{0, 0}, {4, 4}, {4, 0}, {0, 4}}) {
    rapidjson::Value p(rapidjson::kArrayType);
    p.PushBack(x, alloc).PushBack(z, alloc);
    shape.PushBack(p, alloc);
  }
  bowtie["roomShape"] = shape;

  rapidjson::Value nan_room(rooms[0], alloc);
  nan_room["id"].SetString("nanroom", alloc);
  rapidjson::Value& objects = nan_room["objList"];
  ASSERT_GT(objects.Size(), 0u);
  objects[objects.Size() - 1]["translate"][1].SetDouble(std::nan(""));

  rooms.PushBack(bowtie, alloc);
  rooms.PushBack(nan_room, alloc);
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer, rapidjson::UTF8<>, rapidjson::UTF8<>,
                    rapidjson::CrtAllocator, rapidjson::kWriteNanAndInfFlag>
      writer(buffer);
  ASSERT_TRUE(doc.Accept(writer));
  const std::string mixed = buffer.GetString();
  ASSERT_THAT(mixed, HasSubstr("NaN"));

  const fs::path bad = r / "bad";
  fs::create_directories(bad);
  WriteFile(bad / "mixed.json", mixed);
  const fs::path out = r / "O_bad";
  const RunResult run = RunHyperlayout("layout --store " + (r / "S").string() + " --in " +
                                           bad.string() + " --out " + out.string() + " --seed 7",
                                       r);
  EXPECT_EQ(run.exit_code, 2) << run.out << run.err;  // `layout`: 2 when some room failed
  EXPECT_THAT(run.err, AllOf(HasSubstr("file 'mixed.json'"), HasSubstr("room 'bowtie'"),
                             HasSubstr("roomShape")));
  EXPECT_THAT(run.err,
              AllOf(HasSubstr("room 'nanroom'"), HasSubstr(".translate: [1] is not finite")));
  EXPECT_THAT(run.err, Not(HasSubstr("room '" + good_id + "'")));

  // The file is written: the good room laid out, the bad ones as they were read.
  const std::string written = ReadFile(out / "layouts/mixed.json");
  rapidjson::Document result;
  result.Parse<kParseFlags>(written.c_str());
  ASSERT_FALSE(result.HasParseError()) << written;
  ASSERT_EQ(result["rooms"].Size(), 3u);
  EXPECT_EQ(result["rooms"][0]["id"].GetString(), good_id);
  EXPECT_TRUE(result["rooms"][0].HasMember("layoutStats"));
  EXPECT_FALSE(result["rooms"][1].HasMember("layoutStats"));
  EXPECT_FALSE(result["rooms"][2].HasMember("layoutStats"));
  const rapidjson::Value& nan_objects = result["rooms"][2]["objList"];
  EXPECT_TRUE(std::isnan(nan_objects[nan_objects.Size() - 1]["translate"][1].GetDouble()));
  EXPECT_TRUE(fs::exists(out / "stats.json"));
  rapidjson::Document stats;
  const std::string stats_text = ReadFile(out / "stats.json");
  stats.Parse(stats_text.c_str());
  ASSERT_FALSE(stats.HasParseError());
  EXPECT_EQ(stats["rooms_laid_out"].GetInt(), 1);
  EXPECT_EQ(stats["rooms_failed"].GetInt(), 2);
  // Each failure is a line of errors.jsonl naming the file and the room.
  const std::string errors = ReadFile(out / "errors.jsonl");
  EXPECT_EQ(std::count(errors.begin(), errors.end(), '\n'), 2) << errors;
  EXPECT_THAT(errors, AllOf(HasSubstr("{\"file\":\"mixed.json\""), HasSubstr("room 'bowtie'"),
                            HasSubstr("room 'nanroom'"), HasSubstr("roomShape")));

  // A file none of whose rooms is laid out gets no layout file, only its errors.
  const fs::path only_bad = r / "only_bad";
  fs::create_directories(only_bad);
  rapidjson::Document lone;
  lone.Parse<kParseFlags>(mixed.c_str());
  lone["rooms"].Erase(lone["rooms"].Begin());
  rapidjson::StringBuffer lone_buffer;
  rapidjson::Writer<rapidjson::StringBuffer, rapidjson::UTF8<>, rapidjson::UTF8<>,
                    rapidjson::CrtAllocator, rapidjson::kWriteNanAndInfFlag>
      lone_writer(lone_buffer);
  ASSERT_TRUE(lone.Accept(lone_writer));
  WriteFile(only_bad / "bad-only.json", lone_buffer.GetString());
  const fs::path out2 = r / "O_only_bad";
  const RunResult run2 = RunHyperlayout("layout --store " + (r / "S").string() + " --in " +
                                            only_bad.string() + " --out " + out2.string(),
                                        r);
  EXPECT_EQ(run2.exit_code, 2) << run2.err;
  EXPECT_FALSE(fs::exists(out2 / "layouts/bad-only.json"));
  EXPECT_THAT(ReadFile(out2 / "errors.jsonl"), HasSubstr("bad-only.json"));
}

// The command line's conventions: usage errors exit 2 naming the argument, errors exit 1 naming
// the path, and a command that reads a store never creates one.
// Ctrl-C: the files finished so far stay on disk, whole, and stats.json covers exactly them.
TEST_F(LayoutCliTest, CtrlCLeavesEveryFinishedRoomOnDiskAndSaysHowMany) {
  const fs::path r = FreshDir("layout-interrupt");
  ASSERT_EQ(
      RunHyperlayout("corpus --rooms 10000 --seed 5 --out " + (r / "C").string(), r).exit_code, 0);
  const fs::path out = r / "O";
  hl::cluster_test::Child layout(
      {"layout", "--store", (*root_ / "S").string(), "--in", (r / "C/rooms").string(), "--out",
       out.string(), "--seed", "7", "--threads", "1", "--no-previews"},
      (r / "layout").string());
  // Interrupted once some rooms are written.
  for (int i = 0; i < 3000 && JsonNames(out / "layouts").size() < 50; ++i) usleep(10'000);
  ASSERT_GE(JsonNames(out / "layouts").size(), 50u);
  layout.Signal(SIGINT);
  ASSERT_EQ(layout.Wait(absl::Seconds(60)), 130) << layout.Stderr();
  EXPECT_THAT(layout.Stderr(), HasSubstr("layout: interrupted: "));
  const std::vector<std::string> written = JsonNames(out / "layouts");
  EXPECT_LT(written.size(), 10000u);
  rapidjson::Document stats;
  stats.Parse(ReadFile(out / "stats.json").c_str());
  ASSERT_TRUE(stats.IsObject() && stats.HasMember("per_room"));
  std::set<std::string> reported;
  for (const auto& room : stats["per_room"].GetArray()) reported.insert(room["file"].GetString());
  EXPECT_EQ(reported, std::set<std::string>(written.begin(), written.end()));
  for (const std::string& name : written) {
    rapidjson::Document d;
    d.Parse(ReadFile(out / "layouts" / name).c_str());
    ASSERT_FALSE(d.HasParseError()) << name;
  }
  EXPECT_THAT(layout.Stderr(), HasSubstr(std::to_string(written.size()) + " room layouts"));
}

TEST_F(LayoutCliTest, UsageErrorsExitTwoAndMissingPathsAreNamedErrors) {
  const fs::path& r = *root_;
  RunResult run = RunHyperlayout("layotu --in x", r);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("unknown command 'layotu'"));
  run =
      RunHyperlayout("layout --store " + (r / "S").string() + " --in " + (r / "B/rooms").string() +
                         " --out " + (r / "O_bogus").string() + " --bogus",
                     r);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--bogus"));
  run = RunHyperlayout("--log-level loud corpus --rooms 1 --out " + (r / "C_loud").string(), r);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_THAT(run.err, HasSubstr("--log-level"));
  EXPECT_FALSE(fs::exists(r / "C_loud"));
  run = RunHyperlayout("layout --help", r);
  EXPECT_EQ(run.exit_code, 0);
  run = RunHyperlayout("corpus --rooms 1 --log-level warn --out " + (r / "C_warn").string(), r);
  EXPECT_EQ(run.exit_code, 0) << run.err;

  run = RunHyperlayout("layout --store " + (r / "S").string() + " --in " +
                           (r / "no-such-input").string() + " --out " + (r / "O_none").string(),
                       r);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.err, HasSubstr((r / "no-such-input").string()));
  for (const std::string& command :
       {"layout --in " + (r / "B/rooms").string() + " --out " + (r / "O_typo").string() +
            " --store ",
        std::string("priors stats --store "), std::string("store --listen 127.0.0.1:0 --store "),
        std::string("coordinator --listen 127.0.0.1:0 --store ")}) {
    const fs::path typo = r / "typo-store";
    run = RunHyperlayout(command + typo.string(), r);
    EXPECT_EQ(run.exit_code, 1) << command << run.err;
    EXPECT_THAT(run.err, HasSubstr(typo.string())) << command;
    EXPECT_FALSE(fs::exists(typo)) << command << " created the store";
  }
  // A store that no learning run finished in: its layouts would be laid out without priors.
  const fs::path unpublished = r / "unpublished-store";
  ASSERT_TRUE(store::OpenRocksDbStore(unpublished.string()).ok());
  for (const std::string& command : {"layout --in " + (r / "B/rooms").string() + " --out " +
                                         (r / "O_unpublished").string() + " --store ",
                                     std::string("store --listen 127.0.0.1:0 --store "),
                                     std::string("coordinator --listen 127.0.0.1:0 --store ")}) {
    run = RunHyperlayout(command + unpublished.string(), r);
    EXPECT_EQ(run.exit_code, 1) << command << run.err;
    EXPECT_THAT(run.err,
                AllOf(HasSubstr(unpublished.string()), HasSubstr("no prior version is published")))
        << command;
  }
}

// Room ids that make no file name: one of 5,000 characters, and two in one file that are equal
// once unsafe characters are replaced ("a/b" and "a?b"). Every room is laid out, every preview
// written under a unique name of at most 255 bytes, and stats.json too.
TEST_F(LayoutCliTest, LongAndCollidingRoomIdsGetSafeUniquePreviewNames) {
  const fs::path& r = *root_;
  const std::string source = JsonNames(r / "B/rooms").front();
  auto with_ids = [&](const std::vector<std::string>& ids) {
    rapidjson::Document doc;
    const std::string text = ReadFile(r / "B/rooms" / source);
    doc.Parse<kParseFlags>(text.c_str());
    EXPECT_FALSE(doc.HasParseError());
    auto& alloc = doc.GetAllocator();
    rapidjson::Value rooms(rapidjson::kArrayType);
    for (const std::string& id : ids) {
      rapidjson::Value room(doc["rooms"][0], alloc);
      room["id"].SetString(id.c_str(), static_cast<rapidjson::SizeType>(id.size()), alloc);
      rooms.PushBack(room, alloc);
    }
    doc["rooms"] = rooms;
    rapidjson::StringBuffer buffer;
    rapidjson::Writer<rapidjson::StringBuffer> writer(buffer);
    EXPECT_TRUE(doc.Accept(writer));
    return std::string(buffer.GetString());
  };
  const fs::path in = r / "names_in";
  fs::create_directories(in);
  WriteFile(in / "long.json", with_ids({std::string(5000, 'x')}));
  WriteFile(in / "pair.json", with_ids({"a/b", "a?b"}));
  const fs::path out = r / "O_names";
  const RunResult run = RunHyperlayout("layout --store " + (r / "S").string() + " --in " +
                                           in.string() + " --out " + out.string() + " --seed 7",
                                       r);
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_EQ(JsonNames(out / "layouts"), (std::vector<std::string>{"long.json", "pair.json"}));
  std::set<std::string> previews;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "previews", ec)) {
    previews.insert(e.path().filename().string());
    EXPECT_LE(e.path().filename().string().size(), 255u) << e.path();
  }
  EXPECT_EQ(previews.size(), 3u);
  rapidjson::Document stats;
  const std::string stats_text = ReadFile(out / "stats.json");
  stats.Parse(stats_text.c_str());
  ASSERT_FALSE(stats.HasParseError()) << stats_text;
  EXPECT_EQ(stats["rooms_laid_out"].GetInt(), 3);
}

}  // namespace
}  // namespace hl::cli_test
