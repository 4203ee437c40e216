// `hyperlayout priors import` + `priors stats --json` end to end, on the reference prior files
// and on a broken prior folder the test writes.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rapidjson/document.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class PriorsCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("hl_priors_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs the hyperlayout binary with `args`; stdout and stderr captured separately.
  RunResult Run(const std::string& args) { return RunHyperlayout(args, dir_); }

  // Parses `priors stats --json` output: (dominant, secondary) -> count, plus the whole document.
  std::map<std::pair<std::string, std::string>, int> StatsPairs(const std::string& json,
                                                                rapidjson::Document* doc) {
    doc->Parse(json.c_str());
    std::map<std::pair<std::string, std::string>, int> pairs;
    EXPECT_FALSE(doc->HasParseError()) << json;
    if (doc->HasParseError() || !doc->IsObject() || !doc->HasMember("pairwise")) return pairs;
    for (const auto& p : (*doc)["pairwise"].GetArray()) {
      pairs[{p["dominant"].GetString(), p["secondary"].GetString()}] = p["count"].GetInt();
    }
    return pairs;
  }

  fs::path dir_;
};

TEST_F(PriorsCliTest, ImportingReferencePriorsKeepsEverySample) {
  // The project's fixture in the reference system's format (tests/data/README.md).
  const fs::path from = fs::path(HL_TEST_DATA_DIR) / "reference/priors/pos-orient-3";
  const fs::path models = fs::path(HL_TEST_DATA_DIR) / "reference/models.json";
  ASSERT_TRUE(fs::is_directory(from)) << "missing test data folder " << from;
  ASSERT_TRUE(fs::is_regular_file(models)) << "missing test data file " << models;
  const fs::path store = dir_ / "store";
  RunResult import = Run("priors import --from " + from.string() + " --models " + models.string() +
                         " --store " + store.string());
  ASSERT_EQ(import.exit_code, 0) << import.out << import.err;

  // Expected counts straight from the files: every list's length.
  std::map<std::pair<std::string, std::string>, int> expected;
  for (const auto& entry : fs::directory_iterator(from)) {
    if (entry.path().extension() != ".json") continue;
    const std::string dominant = entry.path().stem().string();
    const std::string text = ReadFile(entry.path());
    rapidjson::Document doc;
    doc.Parse(text.c_str());
    ASSERT_FALSE(doc.HasParseError()) << entry.path();
    if (doc.IsArray()) continue;  // a pattern chain file (<dominant>-<secondary>.json)
    ASSERT_TRUE(doc.IsObject());
    for (const auto& m : doc.GetObject()) {
      expected[{dominant, m.name.GetString()}] = static_cast<int>(m.value.GetArray().Size());
    }
  }
  EXPECT_EQ(expected.size(), 7u + 5u + 4u);  // tests/data/generate_fixtures.py
  EXPECT_EQ((expected[{"101", "111"}]), 1200);

  RunResult stats = Run("priors stats --json --store " + store.string());
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  rapidjson::Document doc;
  const auto pairs = StatsPairs(stats.out, &doc);
  EXPECT_EQ(pairs, expected);
  ASSERT_TRUE(doc.IsObject());
  EXPECT_EQ(doc["version"].GetUint64(), 1u);
  EXPECT_EQ(doc["models"].GetUint64(), 346u);             // the whole catalog went in
  EXPECT_EQ(doc["chains"].GetUint64(), expected.size());  // 101-111 imported, the rest built
  EXPECT_EQ(doc["hyper"].GetUint64(), 0u);
  EXPECT_EQ(doc["wall"].GetUint64(), 0u);
  // Exactly one JSON object on stdout.
  EXPECT_EQ(stats.out.find('\n'), stats.out.size() - 1);
}

TEST_F(PriorsCliTest, BadPriorFilesAreReportedAndTheRestIsImported) {
  const fs::path from = dir_ / "broken";
  fs::create_directories(from);
  std::ofstream(from / "models.json") << R"({
    "desk1": {"category": "Desk", "bbox": {"min": [-0.6, 0, -0.35], "max": [0.6, 0.75, 0.35]}},
    "chair1": {"category": "Chair", "bbox": {"min": [-0.25, 0, -0.25], "max": [0.25, 0.9, 0.25]}},
    "lamp1": {"category": "Lamp", "bbox": {"min": [-0.1, 0, -0.1], "max": [0.1, 0.5, 0.1]}}
  })";
  const fs::path priors = from / "priors";
  fs::create_directories(priors);
  std::ofstream(priors / "notjson.json") << "{this is not json";
  std::ofstream(priors / "desk1.json") << R"({
    "chair1": [[0.0, 0.0, -0.6, 0.0], [0.1, 0.0, -0.6], [0.2, 0.0, -0.6, 0.1]],
    "lamp1": [[0.3, 0.75, 0.1, 0.0], [0.31, 0.75, 0.1, 0.0]],
    "ghost7": [[1.0, 0.0, 1.0, 0.0]]
  })";
  std::ofstream(priors / "desk1-chair1.json") << "[[0, 1], [1, 99]]";

  const fs::path store = dir_ / "store";
  RunResult import = Run("priors import --from " + priors.string() + " --models " +
                         (from / "models.json").string() + " --store " + store.string());
  EXPECT_EQ(import.exit_code, 2) << import.out << import.err;  // imported, with skips
  EXPECT_THAT(import.err, HasSubstr("notjson.json"));
  EXPECT_THAT(import.err, HasSubstr("desk1.json"));
  EXPECT_THAT(import.err, HasSubstr("ghost7"));
  EXPECT_THAT(import.err, HasSubstr("desk1-chair1.json"));
  EXPECT_THAT(import.out, HasSubstr("skipped"));

  RunResult stats = Run("priors stats --json --store " + store.string());
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  rapidjson::Document doc;
  const auto pairs = StatsPairs(stats.out, &doc);
  // The 3-number sample is dropped, its two neighbours stay; lamp1 is untouched; ghost7 is out.
  EXPECT_EQ(pairs.at({"desk1", "chair1"}), 2);
  EXPECT_EQ(pairs.at({"desk1", "lamp1"}), 2);
  EXPECT_EQ(pairs.count({"desk1", "ghost7"}), 0u);
  EXPECT_EQ(doc["models"].GetUint64(), 3u);
}

TEST_F(PriorsCliTest, LearnFromACorpusPublishesANewVersionEachRun) {
  const fs::path corpus = dir_ / "corpus";
  const fs::path store = dir_ / "store";
  ASSERT_EQ(Run("corpus --rooms 150 --out " + corpus.string()).exit_code, 0);
  RunResult learn = Run("learn --corpus " + corpus.string() + " --store " + store.string());
  ASSERT_EQ(learn.exit_code, 0) << learn.out << learn.err;
  EXPECT_THAT(learn.out, HasSubstr("prior version 1"));
  EXPECT_THAT(learn.out, HasSubstr("removed"));

  RunResult stats = Run("priors stats --json --store " + store.string());
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  rapidjson::Document doc;
  const auto pairs = StatsPairs(stats.out, &doc);
  ASSERT_FALSE(pairs.empty());
  // The catalog the corpus wrote, entry for entry.
  rapidjson::Document models;
  const std::string models_text = ReadFile(corpus / "models.json");
  models.Parse(models_text.c_str());
  ASSERT_TRUE(models.IsObject());
  EXPECT_EQ(doc["models"].GetUint64(), models.MemberCount());
  EXPECT_EQ(doc["chains"].GetUint64(), pairs.size());
  for (const auto& [key, count] : pairs) EXPECT_GT(count, 0) << key.first << " -> " << key.second;

  ASSERT_EQ(Run("learn --corpus " + corpus.string() + " --store " + store.string()).exit_code, 0);
  RunResult again = Run("priors stats --json --store " + store.string());
  rapidjson::Document doc2;
  EXPECT_EQ(StatsPairs(again.out, &doc2), pairs);  // same corpus, same priors
  EXPECT_EQ(doc2["version"].GetUint64(), 2u);

  RunResult dump =
      Run("priors dump --store " + store.string() + " --dominant " + pairs.begin()->first.first);
  ASSERT_EQ(dump.exit_code, 0) << dump.err;
  EXPECT_THAT(dump.out, HasSubstr("pairwise " + pairs.begin()->first.first + " -> " +
                                  pairs.begin()->first.second));
}

TEST_F(PriorsCliTest, StatsOnAMissingStoreFails) {
  RunResult stats = Run("priors stats --json --store " + (dir_ / "nothing").string());
  EXPECT_EQ(stats.exit_code, 1);
  EXPECT_THAT(stats.err, HasSubstr("nothing"));
}

}  // namespace
}  // namespace hl::cli_test
