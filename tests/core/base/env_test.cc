// The operating system's Env: what each method does, and that every failure of one kind comes
// back with one code.
#include "core/base/env.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace hl::base {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

class PosixEnvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/hl_env_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void Touch(const std::string& name, const std::string& text = "{}") {
    std::ofstream(dir_ + "/" + name) << text;
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }

  Env& env_ = *Env::Default();
  std::string dir_;
};

TEST_F(PosixEnvTest, ReadsBackWhatWasWrittenAtomicallyAndLeavesNoTemporaryFile) {
  const std::string path = dir_ + "/a.json";
  ASSERT_TRUE(env_.WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(env_.WriteFileAtomically(path, std::string("second\0bytes", 12)).ok());
  absl::StatusOr<std::string> read = env_.ReadFile(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, std::string("second\0bytes", 12));
  EXPECT_THAT(Names(), ElementsAre("a.json"));
}

TEST_F(PosixEnvTest, AReaderOfTheReplacedFileKeepsItsOldContentsWhole) {
  const std::string path = dir_ + "/a.json";
  ASSERT_TRUE(env_.WriteFileAtomically(path, "old contents").ok());
  std::ifstream old_reader(path);  // opened before the file is replaced
  ASSERT_TRUE(env_.WriteFileAtomically(path, "new").ok());
  std::string seen;
  std::getline(old_reader, seen);
  EXPECT_EQ(seen, "old contents");  // the old file, not overwritten in place
  EXPECT_EQ(env_.ReadFile(path).value_or(""), "new");
  EXPECT_THAT(Names(), ElementsAre("a.json"));
}

TEST_F(PosixEnvTest, WritesAFileInTheWorkingFolder) {
  const fs::path before = fs::current_path();
  fs::current_path(dir_);
  const absl::Status s = env_.WriteFileAtomically("here.json", "x");
  fs::current_path(before);
  ASSERT_TRUE(s.ok()) << s;
  EXPECT_EQ(env_.ReadFile(dir_ + "/here.json").value_or(""), "x");
  EXPECT_THAT(Names(), ElementsAre("here.json"));
}

TEST_F(PosixEnvTest, AFailedWriteLeavesTheFolderAsItWas) {
  const absl::Status s = env_.WriteFileAtomically(dir_ + "/missing/a.json", "x");
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound) << s;
  EXPECT_THAT(s.message(), HasSubstr(dir_ + "/missing/a.json"));
  fs::create_directories(dir_ + "/b.json");  // a folder where the file should go
  const absl::Status over_folder = env_.WriteFileAtomically(dir_ + "/b.json", "x");
  EXPECT_EQ(over_folder.code(), absl::StatusCode::kFailedPrecondition) << over_folder;
  EXPECT_THAT(Names(), ElementsAre("b.json"));  // no temporary file left
}

TEST_F(PosixEnvTest, ReadingNamesThePathAndTheKindOfFailure) {
  absl::StatusOr<std::string> missing = env_.ReadFile(dir_ + "/nothing.json");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("nothing.json"));
  absl::StatusOr<std::string> folder = env_.ReadFile(dir_);
  EXPECT_EQ(folder.status().code(), absl::StatusCode::kFailedPrecondition) << folder.status();
}

TEST_F(PosixEnvTest, ListsTheJsonFilesOfAFolderSortedByName) {
  Touch("b.json");
  Touch("a.json");
  Touch("c.txt");
  Touch(".hidden.json");
  fs::create_directories(dir_ + "/d.json");
  fs::create_symlink(dir_ + "/a.json", dir_ + "/e.json");
  fs::create_symlink(dir_ + "/d.json", dir_ + "/f.json");  // names a folder
  absl::StatusOr<std::vector<std::string>> files = env_.ListJsonFiles(dir_);
  ASSERT_TRUE(files.ok()) << files.status();
  EXPECT_THAT(*files, ElementsAre(dir_ + "/a.json", dir_ + "/b.json", dir_ + "/e.json"));
  absl::StatusOr<std::vector<std::string>> slash = env_.ListJsonFiles(dir_ + "/");
  ASSERT_TRUE(slash.ok());
  EXPECT_EQ(*slash, *files);
}

TEST_F(PosixEnvTest, ListingStopsAtTheLimit) {
  for (int i = 0; i < 5; ++i) Touch(std::to_string(i) + ".json");
  EXPECT_EQ(env_.ListJsonFiles(dir_, 5).value().size(), 5u);
  const absl::Status over = env_.ListJsonFiles(dir_, 4).status();
  EXPECT_EQ(over.code(), absl::StatusCode::kResourceExhausted) << over;
  EXPECT_THAT(over.message(), HasSubstr("more than 4"));
  EXPECT_EQ(env_.ListJsonFiles(dir_ + "/none").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(PosixEnvTest, TheInputsOfAFileAreTheFileAndOfAFolderItsJsonFiles) {
  Touch("a.json");
  Touch("notes.txt");
  EXPECT_THAT(ListJsonInputs(env_, dir_).value(), ElementsAre(dir_ + "/a.json"));
  EXPECT_THAT(ListJsonInputs(env_, dir_ + "/notes.txt").value(), ElementsAre(dir_ + "/notes.txt"));
  EXPECT_EQ(ListJsonInputs(env_, dir_ + "/none").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(PosixEnvTest, CreatesNestedFoldersAndAcceptsExistingOnes) {
  ASSERT_TRUE(env_.CreateDirectories(dir_ + "/x/y/z").ok());
  EXPECT_TRUE(fs::is_directory(dir_ + "/x/y/z"));
  EXPECT_TRUE(env_.CreateDirectories(dir_ + "/x/y").ok());
  Touch("file");
  EXPECT_EQ(env_.CreateDirectories(dir_ + "/file").code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(env_.CreateDirectories(dir_ + "/file/sub").code(), absl::StatusCode::kNotFound);
}

TEST(FileErrorTest, OneCodePerKindOfFailure) {
  EXPECT_EQ(FileError(ENOENT, "read", "p").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(FileError(ENOTDIR, "read", "p").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(FileError(EACCES, "write", "p").code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(FileError(EROFS, "write", "p").code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(FileError(ENOSPC, "write", "p").code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(FileError(EDQUOT, "write", "p").code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(FileError(EISDIR, "read", "p").code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(FileError(EIO, "read", "p").code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(FileError(ENOSPC, "write", "out/a.json").message(),
            "cannot write 'out/a.json': No space left on device");
}

TEST(EnvClockTest, NowMicrosNeverGoesBack) {
  Env& env = *Env::Default();
  int64_t last = env.NowMicros();
  for (int i = 0; i < 1000; ++i) {
    const int64_t now = env.NowMicros();
    EXPECT_GE(now, last);
    last = now;
  }
}

}  // namespace
}  // namespace hl::base
