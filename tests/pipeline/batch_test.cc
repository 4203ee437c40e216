// The single-process batch: outputs of design 6, bad input per room, byte-identical reruns.
#include "pipeline/batch.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <regex>

#include "core/formats/sk_format.h"
#include "store/prior_store.h"
#include "tests/testing/scene_builders.h"
#include "tests/testing/test_data.h"

namespace hl::layout {
namespace {

namespace fs = std::filesystem;
using ::hl::testing::Door;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::ReadFile;
using ::hl::testing::RectRoom;
using ::hl::testing::WriteFile;
using ::testing::HasSubstr;

constexpr double kPi = geometry::kPi;

// The layout file without its timing fields (the only part allowed to differ between runs).
std::string WithoutTiming(const std::string& json) {
  static const std::regex timing(
      "\"(groupingUs|priorFetchUs|samplingUs|arrangingUs|totalUs)\":[0-9]+");
  return std::regex_replace(json, timing, "");
}

class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hl_batch_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    store_ = store::NewMemoryStore();
    store::WriteBatch batch;
    batch.version = 1;
    for (const auto& m : {MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true),
                          MakeModel("chair", "chair", {0.5, 0.9, 0.5}),
                          MakeModel("lamp", "table lamp", {0.2, 0.4, 0.2}, scene::Tier::kSurface),
                          MakeModel("shelf", "bookshelf", {1.0, 2.0, 0.4})}) {
      catalog_.Add(m);
      batch.models.push_back(m);
    }
    priors::PairwisePriors chair{"desk", "chair", {}, 0, 0, {}};
    priors::PairwisePriors lamp{"desk", "lamp", {}, 0, 0, {}};
    for (int i = 0; i < 6; ++i) {
      chair.poses.push_back({0.01 * i, 0, 0.5, kPi});
      lamp.poses.push_back({-0.4 + 0.01 * i, 0.75, -0.1, 0});
    }
    batch.pairwise = {chair, lamp};
    ASSERT_TRUE(store_->Write(batch).ok());
    ASSERT_TRUE(store_->PutMeta({1, "test", ""}).ok());

    scene::Room study = RectRoom("study", 3.5, 3);
    study.openings = {Door("door", 0.3, -0.05, 1.2, 0.05)};
    study.objects = {MakeObject("d", "desk"), MakeObject("c", "chair"), MakeObject("l", "lamp"),
                     MakeObject("s", "shelf")};
    const scene::Room empty = RectRoom("bare", 3, 3);
    WriteFile(dir_ / "in" / "a.json", formats::WriteSkDocument({study, empty}, catalog_, "test"));
    WriteFile(dir_ / "in" / "b_empty.json", "{\"rooms\": []}");
    std::string bad = formats::WriteSkDocument({study}, catalog_, "test");
    const size_t at = bad.find("\"translate\":[", bad.find("\"modelId\":\"desk\""));
    bad = bad.substr(0, at) + "\"translate\":[NaN," + bad.substr(bad.find(',', at + 13) + 1);
    WriteFile(dir_ / "in" / "c_nan.json", bad);
    WriteFile(dir_ / "in" / "d_broken.json", "{\"rooms\": [");
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  scene::ModelCatalog catalog_;
  std::unique_ptr<store::PriorStore> store_;
};

TEST_F(BatchTest, WritesLayoutsPreviewsAndStatsAndReportsBadInputPerRoom) {
  pipeline::BatchOptions options;
  options.threads = 2;
  absl::StatusOr<pipeline::BatchReport> report = pipeline::LayoutInputs(
      (dir_ / "in").string(), *store_, store_.get(), options, (dir_ / "out").string());
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->files, 4);
  std::map<std::string, const RoomRecord*> by_key;
  for (const auto& r : report->records) by_key[r.file + "/" + r.room_id] = &r;
  ASSERT_TRUE(by_key.count("a.json/study"));
  EXPECT_TRUE(by_key["a.json/study"]->ok) << by_key["a.json/study"]->error;
  EXPECT_EQ(by_key["a.json/study"]->stats.hyper_used, 1);  // generated in-process, then used
  ASSERT_TRUE(by_key.count("a.json/bare"));
  EXPECT_TRUE(by_key["a.json/bare"]->ok);
  ASSERT_TRUE(by_key.count("b_empty.json/"));
  EXPECT_THAT(by_key["b_empty.json/"]->error, HasSubstr("empty room list"));
  // The desk's translate holds a NaN: the room is rejected with its field named.
  std::vector<std::string> nan_errors;
  for (const auto& r : report->records) {
    if (r.file == "c_nan.json" && !r.ok) nan_errors.push_back(r.error);
  }
  EXPECT_THAT(nan_errors, ::testing::Contains(HasSubstr("translate")));
  ASSERT_TRUE(by_key.count("d_broken.json/"));
  EXPECT_FALSE(by_key["d_broken.json/"]->ok);

  // The generated hyper-relation is in the store.
  auto hyper = store_->GetHyper(priors::HyperKey::Make("desk", {"chair", "lamp"}));
  ASSERT_TRUE(hyper.ok());
  EXPECT_NE(*hyper, nullptr);

  EXPECT_TRUE(fs::exists(dir_ / "out" / "layouts" / "a.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "previews" / "a_study.svg"));
  const std::string layout = ReadFile(dir_ / "out" / "layouts" / "a.json");
  EXPECT_THAT(layout, HasSubstr("\"placed\":true"));
  EXPECT_THAT(layout, HasSubstr("\"parentId\":\"d\""));
  EXPECT_THAT(layout, HasSubstr("layoutStats"));
  const std::string stats = ReadFile(dir_ / "out" / "stats.json");
  EXPECT_THAT(stats, HasSubstr("\"buckets\":[{\"crowding_lo\":0"));
  EXPECT_THAT(stats, HasSubstr("\"room\":\"study\""));
}

TEST_F(BatchTest, OutputsAreByteIdenticalWithOneAndTwoThreadsAndSeveralLayoutsPerRoom) {
  pipeline::BatchOptions options;
  options.layouts_per_room = 2;
  options.threads = 1;
  ASSERT_TRUE(pipeline::LayoutInputs((dir_ / "in" / "a.json").string(), *store_, store_.get(),
                                     options, (dir_ / "one").string())
                  .ok());
  options.threads = 2;
  absl::StatusOr<pipeline::BatchReport> two = pipeline::LayoutInputs(
      (dir_ / "in" / "a.json").string(), *store_, store_.get(), options, (dir_ / "two").string());
  ASSERT_TRUE(two.ok());
  for (const char* name : {"a_0.json", "a_1.json"}) {
    const std::string a = WithoutTiming(ReadFile(dir_ / "one" / "layouts" / name));
    ASSERT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, WithoutTiming(ReadFile(dir_ / "two" / "layouts" / name))) << name;
  }
  EXPECT_NE(ReadFile(dir_ / "one" / "layouts" / "a_0.json"),
            ReadFile(dir_ / "one" / "layouts" / "a_1.json"));
  EXPECT_TRUE(fs::exists(dir_ / "two" / "previews" / "a_1_study.svg"));
  EXPECT_EQ(StatsJson(two->records, false), StatsJson(two->records, false));
}

// Progress comes after every 256 files and at the end, in order; a cancel stops the batch with
// the files done so far written and reported (every written file has its record), and the rest
// not laid out.
TEST_F(BatchTest, ProgressComesPerChunkAndACancelKeepsTheFilesDone) {
  scene::Room study = RectRoom("study", 3.5, 3);
  study.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  fs::create_directories(dir_ / "many");
  constexpr int kFiles = 600;  // three chunks of at most 256
  for (int i = 0; i < kFiles; ++i) {
    study.id = "s" + std::to_string(i);
    char name[32];
    std::snprintf(name, sizeof name, "f%04d.json", i);
    WriteFile(dir_ / "many" / name, formats::WriteSkDocument({study}, catalog_, "test"));
  }
  std::vector<pipeline::BatchProgress> seen;
  pipeline::BatchOptions options;
  options.threads = 2;
  options.previews = false;
  options.progress = [&](const pipeline::BatchProgress& p) { seen.push_back(p); };
  absl::StatusOr<pipeline::BatchReport> whole = pipeline::LayoutInputs(
      (dir_ / "many").string(), *store_, store_.get(), options, (dir_ / "all").string());
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_FALSE(whole->interrupted);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].files_done, 256);
  EXPECT_EQ(seen[1].files_done, 512);
  EXPECT_EQ(seen[2].files_done, kFiles);
  EXPECT_EQ(seen[2].layouts_done, kFiles);
  EXPECT_EQ(seen[2].layouts_failed, 0);

  // Cancelled once the first 256 files are reported.
  std::atomic<bool> cancel{false};
  options.progress = [&](const pipeline::BatchProgress&) { cancel = true; };
  options.cancelled = [&] { return cancel.load(); };
  absl::StatusOr<pipeline::BatchReport> cut = pipeline::LayoutInputs(
      (dir_ / "many").string(), *store_, store_.get(), options, (dir_ / "cut").string());
  ASSERT_TRUE(cut.ok()) << cut.status();
  EXPECT_TRUE(cut->interrupted);
  EXPECT_EQ(cut->files, kFiles);
  // The files in flight when it came are finished; none is begun after it.
  EXPECT_GE(cut->records.size(), 256u);
  EXPECT_LT(cut->records.size(), 300u);
  size_t written = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "cut" / "layouts"))
    written += e.is_regular_file();
  EXPECT_EQ(written, cut->records.size());
  // What was laid out is what the whole run laid out, byte for byte (timing aside).
  for (const auto& r : cut->records) {
    EXPECT_EQ(WithoutTiming(ReadFile(dir_ / "cut" / "layouts" / r.file)),
              WithoutTiming(ReadFile(dir_ / "all" / "layouts" / r.file)))
        << r.file;
  }
}

// A .jsonl input is read a line at a time: line N is the document <file>.lineN.json, laid out as
// the same document in a file is (the same bytes, timing aside); a bad line is its own record and
// the others go on; empty lines are skipped; progress does not know the total beforehand.
TEST_F(BatchTest, JsonLinesInputIsLaidOutALineAtATimeAsFilesAre) {
  std::string doc = ReadFile(dir_ / "in" / "a.json");
  while (!doc.empty() && doc.back() == '\n') doc.pop_back();
  ASSERT_EQ(doc.find('\n'), std::string::npos);
  scene::Room other = RectRoom("other", 4, 3);
  other.objects = {MakeObject("d", "desk"), MakeObject("c", "chair")};
  WriteFile(dir_ / "rooms.jsonl", doc + "\n\n{\"rooms\": [\n" +
                                      formats::WriteSkDocument({other}, catalog_, "test") + "\n");
  pipeline::BatchOptions options;
  options.threads = 2;
  options.previews = false;
  std::vector<pipeline::BatchProgress> seen;
  options.progress = [&](const pipeline::BatchProgress& p) { seen.push_back(p); };
  absl::StatusOr<pipeline::BatchReport> lines = pipeline::LayoutInputs(
      (dir_ / "rooms.jsonl").string(), *store_, store_.get(), options, (dir_ / "lines").string());
  ASSERT_TRUE(lines.ok()) << lines.status();
  EXPECT_EQ(lines->files, 3);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].files, 0);
  EXPECT_EQ(seen[0].files_done, 3);
  std::map<std::string, const RoomRecord*> by_key;
  for (const auto& r : lines->records) by_key[r.file + "/" + r.room_id] = &r;
  ASSERT_TRUE(by_key.count("rooms.jsonl.line1.json/study"));
  EXPECT_TRUE(by_key["rooms.jsonl.line1.json/study"]->ok);
  ASSERT_TRUE(by_key.count("rooms.jsonl.line3.json/"));
  EXPECT_THAT(by_key["rooms.jsonl.line3.json/"]->error, HasSubstr("'rooms.jsonl.line3.json'"));
  ASSERT_TRUE(by_key.count("rooms.jsonl.line4.json/other"));
  EXPECT_TRUE(by_key["rooms.jsonl.line4.json/other"]->ok);

  ASSERT_TRUE(pipeline::LayoutInputs((dir_ / "in" / "a.json").string(), *store_, store_.get(),
                                     options, (dir_ / "file").string())
                  .ok());
  const std::string from_line = ReadFile(dir_ / "lines" / "layouts" / "rooms.jsonl.line1.json");
  ASSERT_FALSE(from_line.empty());
  EXPECT_EQ(WithoutTiming(from_line),
            WithoutTiming(ReadFile(dir_ / "file" / "layouts" / "a.json")));
  EXPECT_TRUE(fs::exists(dir_ / "lines" / "layouts" / "rooms.jsonl.line4.json"));
  EXPECT_FALSE(fs::exists(dir_ / "lines" / "layouts" / "rooms.jsonl.line3.json"));
}

}  // namespace
}  // namespace hl::layout
