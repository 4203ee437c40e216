// `hyperlayout learn --if-empty` end to end: it learns into a missing or empty store and leaves
// a store that holds a prior version as it is, without reading the corpus.
#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/cli/cli_test_helpers.h"

namespace hl::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class LearnCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult Run(const std::string& args) { return RunHyperlayout(args, dir_); }

  fs::path dir_;
};

TEST_F(LearnCliTest, IfEmptyLearnsOnceAndLeavesAPublishedStoreAlone) {
  const std::string corpus = (dir_ / "corpus").string();
  const std::string store = (dir_ / "store").string();
  ASSERT_EQ(Run("corpus --rooms 40 --out " + corpus).exit_code, 0);
  fs::create_directories(store);  // an empty folder, as a fresh volume is, counts as no store

  const RunResult first = Run("learn --if-empty --corpus " + corpus + " --store " + store);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.out, HasSubstr("prior version 1"));

  // The corpus is not even read: a missing one is no error.
  const RunResult second =
      Run("learn --if-empty --corpus " + (dir_ / "gone").string() + " --store " + store);
  EXPECT_EQ(second.exit_code, 0) << second.err;
  EXPECT_THAT(second.out, HasSubstr("already holds prior version 1: nothing to do"));

  // Without the flag, learning publishes a new version as always.
  const RunResult again = Run("learn --corpus " + corpus + " --store " + store);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("prior version 2"));
}

TEST_F(LearnCliTest, IfEmptyIntoAFolderThatIsNoStoreIsAnError) {
  fs::create_directories(dir_ / "store");
  WriteFile(dir_ / "store/notes.txt", "not a store\n");
  const RunResult r = Run("learn --if-empty --corpus " + (dir_ / "corpus").string() + " --store " +
                          (dir_ / "store").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("learn: "));
}

}  // namespace
}  // namespace hl::cli_test
