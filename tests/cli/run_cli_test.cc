// `hyperlayout run`, the README's main command, on a small default corpus: the outputs of design 6
// from the embedded cluster, an offline index page, the same layouts as `hyperlayout layout` on the
// same rooms and priors, and the same files again from a second run that reuses ./var.
#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// File name -> contents with the timing members of layoutStats zeroed.
std::vector<std::pair<std::string, std::string>> Layouts(const fs::path& dir) {
  static const std::regex kTiming(
      "\"(groupingUs|priorFetchUs|samplingUs|arrangingUs|totalUs)\":-?[0-9]+");
  std::vector<std::pair<std::string, std::string>> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    out.emplace_back(e.path().filename().string(),
                     std::regex_replace(ReadFile(e.path()), kTiming, "\"$1\":0"));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(RunCliTest, LaysOutTheDefaultCorpusLikeTheSingleProcessAndAgainWhenRerun) {
  const fs::path root = FreshDir("run");
  const std::string var = (root / "var").string();
  const std::string out = (root / "out").string();
  const std::string args = "run --rooms 150 --var " + var + " --out " + out;
  const RunResult first = RunHyperlayout(args, root);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.out, HasSubstr("150 room layouts (0 failed)"));

  const auto layouts = Layouts(out + "/layouts");
  EXPECT_EQ(layouts.size(), 150u);
  EXPECT_TRUE(fs::exists(out + "/stats.json"));
  EXPECT_FALSE(fs::exists(out + "/.submit")) << "an embedded job leaves no resume file";
  const std::string index = ReadFile(out + "/index.html");
  EXPECT_THAT(index, HasSubstr("<svg"));
  // Readable offline: nothing is fetched (the SVG namespace URI is a name, not a fetch).
  EXPECT_FALSE(std::regex_search(index, std::regex("(src|href)=\"https?:|url\\(https?:")));

  // The embedded cluster's layouts are `hyperlayout layout`'s on the same rooms, priors and seed.
  const RunResult single =
      RunHyperlayout("layout --store " + var + "/priors --in " + var + "/corpus/rooms --out " +
                         (root / "single").string() + " --seed 1 --no-previews",
                     root);
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(Layouts(root / "single/layouts"), layouts);

  // A second run into the same folder is refused (it would mix old files with new ones) and
  // leaves the folder as it was.
  const RunResult refused = RunHyperlayout(args, root);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.err, HasSubstr("'" + out + "' is not empty"));
  EXPECT_THAT(refused.err, HasSubstr("--overwrite"));
  EXPECT_EQ(Layouts(out + "/layouts"), layouts);

  // With --overwrite it reuses the corpus and the priors in --var and writes the same layouts.
  const RunResult second = RunHyperlayout(args + " --overwrite", root);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(Layouts(out + "/layouts"), layouts);

  // A smaller run replaces the report: none of the 150 rooms' files stays beside its 20.
  const RunResult smaller = RunHyperlayout(
      "run --rooms 20 --overwrite --var " + (root / "var20").string() + " --out " + out, root);
  ASSERT_EQ(smaller.exit_code, 0) << smaller.err;
  EXPECT_EQ(Layouts(out + "/layouts").size(), 20u);
  EXPECT_EQ(std::distance(fs::directory_iterator(out + "/previews"), fs::directory_iterator{}), 20);
}

}  // namespace
}  // namespace hl::cli_test
