// `hyperlayout bench --json`: the figures of the text report as one JSON object on stdout, the
// text itself on stderr (a small run: no multi-process clusters); `bench --layout`.
#include <string>

#include "core/base/env.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rapidjson/document.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

using ::testing::HasSubstr;

TEST(BenchCliTest, JsonPrintsTheFiguresAsOneObjectAndTheTextOnStderr) {
  const auto root = FreshDir("bench");
  const RunResult run = RunHyperlayout(
      "bench --rooms 60 --rounds 1 --noop-tasks 2000 --skip-processes --json --dir " +
          (root / "work").string(),
      root);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("configuration (medians)"));
  rapidjson::Document doc;
  doc.Parse(run.out.c_str());
  ASSERT_FALSE(doc.HasParseError()) << run.out;
  EXPECT_EQ(doc["rooms"].GetInt(), 60);
  EXPECT_GE(doc["cores"].GetInt(), 1);
  ASSERT_GE(doc["configurations"].Size(), 2u);
  for (const auto& c : doc["configurations"].GetArray()) {
    EXPECT_GT(c["rooms_per_s"].GetDouble(), 0) << c["name"].GetString();
    EXPECT_GT(c["ratio"].GetDouble(), 0) << c["name"].GetString();
  }
  EXPECT_DOUBLE_EQ(doc["configurations"][0]["ratio"].GetDouble(), 1.0);
  EXPECT_GT(doc["dispatch_tasks_per_s"].GetDouble(), 0);
  EXPECT_GT(doc["crowding"].Size(), 0u);
  int rooms = 0;
  for (const auto& b : doc["crowding"].GetArray()) rooms += b["rooms"].GetInt();
  EXPECT_EQ(rooms, 60);
  EXPECT_TRUE(doc["budgets"].IsObject());
}

// `bench --layout N`: the layout command end to end beside the engine alone, both timed on the
// same rooms; it fails when a run does not write every file.
TEST(BenchCliTest, LayoutPrintsTheEndToEndRateBesideTheEngineAlone) {
  const auto root = FreshDir("bench_layout");
  const RunResult run =
      RunHyperlayout("bench --layout 80 --rounds 1 --dir " + (root / "work").string(), root);
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out;
  EXPECT_THAT(run.out, HasSubstr("bench --layout: 80 rooms in 80 files"));
  EXPECT_THAT(run.out, HasSubstr("engine alone"));
  EXPECT_THAT(run.out, HasSubstr("layout end to end"));
  EXPECT_THAT(run.out, HasSubstr("budgets: layout >= 5000 rooms/s"));
  // The one run's output is kept under --dir: one layout file per input file.
  EXPECT_EQ(hl::base::Env::Default()->ListJsonFiles((root / "work/out-0/layouts").string())->size(),
            80u);
}

}  // namespace
}  // namespace hl::cli_test
