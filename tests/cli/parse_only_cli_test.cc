// HYPERLAYOUT_PARSE_ONLY=1: the command line is parsed and checked as usual (the same usage
// errors, exit 2) and nothing runs: no file written, no port opened, exit 0.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ParseOnlyCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    unsetenv("HYPERLAYOUT_PARSE_ONLY");
    fs::remove_all(dir_);
  }

  RunResult Run(const std::string& args, const char* parse_only) {
    if (parse_only == nullptr) {
      unsetenv("HYPERLAYOUT_PARSE_ONLY");
    } else {
      setenv("HYPERLAYOUT_PARSE_ONLY", parse_only, 1);
    }
    return RunHyperlayout(args, dir_);
  }

  fs::path dir_;
};

TEST_F(ParseOnlyCliTest, ValidCommandLinesRunNothingAndExitZero) {
  const std::string d = dir_.string();
  const std::vector<std::string> commands = {
      "corpus --rooms 5 --out " + d + "/corpus",
      "learn --corpus " + d + "/corpus --store " + d + "/store",
      "run --var " + d + "/var --out " + d + "/out --log-level debug",
      // A non-loopback address without TLS would be refused when run: that is not a parse error.
      "coordinator --listen 0.0.0.0:7070 --state " + d + "/state --store " + d +
          "/missing --health-listen 0.0.0.0:7072 --health-port-file " + d + "/health.port",
      "store --store " + d + "/missing --port-file " + d + "/store.port",
      "worker --coordinator 127.0.0.1:1 --health-listen 127.0.0.1:0",
      "priors stats --store " + d + "/missing",
      "journal salvage --state " + d + "/state",
  };
  for (const std::string& command : commands) {
    const RunResult r = Run(command, "1");
    EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.err;
    EXPECT_EQ(r.out, "") << command;
    EXPECT_EQ(r.err, "") << command;
  }
  // Only the captured output is in the folder: nothing was created.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_THAT(entry.path().filename().string(), ::testing::StartsWith("std")) << entry.path();
  }
  // Without the variable (or with 0) the same command does its work.
  const RunResult corpus = Run("corpus --rooms 5 --out " + d + "/corpus", "0");
  EXPECT_EQ(corpus.exit_code, 0) << corpus.err;
  EXPECT_TRUE(fs::exists(dir_ / "corpus/models.json"));
}

TEST_F(ParseOnlyCliTest, UsageErrorsAreTheSameAsWithoutIt) {
  const std::vector<std::string> commands = {
      "coordinator --no-such-flag",
      "frobnicate --store x",
      "learn --corpus x",                   // --store is required
      "priors import --from a --models b",  // --store is required
      "priors",                             // a subcommand is required
      "worker --slots -1",
      "coordinator --shard-size 0",
      "corpus --rooms many",
      "--log-level loud corpus",
      "store --store",  // a flag without its value
  };
  for (const std::string& command : commands) {
    const RunResult checked = Run(command, "1");
    const RunResult usual = Run(command, nullptr);
    EXPECT_EQ(checked.exit_code, 2) << command << "\n" << checked.err;
    EXPECT_EQ(usual.exit_code, 2) << command << "\n" << usual.err;
    EXPECT_EQ(checked.err, usual.err) << command;
    EXPECT_NE(checked.err, "") << command;
  }
}

TEST_F(ParseOnlyCliTest, OnlyOneAndZeroAreAccepted) {
  const RunResult r = Run("corpus --out " + dir_.string() + "/corpus", "yes");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("HYPERLAYOUT_PARSE_ONLY 'yes'"));
  EXPECT_FALSE(fs::exists(dir_ / "corpus"));
}

TEST_F(ParseOnlyCliTest, HelpFooterDocumentsIt) {
  const RunResult r = Run("--help", nullptr);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("HYPERLAYOUT_PARSE_ONLY=1"));
}

}  // namespace
}  // namespace hl::cli_test
