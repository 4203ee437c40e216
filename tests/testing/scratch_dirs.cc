#include "tests/testing/scratch_dirs.h"

#include <unistd.h>

#include <filesystem>
#include <vector>

#include "core/base/mutex.h"
#include "gtest/gtest.h"

namespace hl::testing {
namespace {

namespace fs = std::filesystem;

// Whose a folder is: the test, the suite, or the program that was running when it was made.
enum class Owner { kTest, kSuite, kProgram };

struct Made {
  std::string dir;
  Owner owner;
};

class ScratchDirRemover : public ::testing::EmptyTestEventListener {
 public:
  void Add(std::string dir) {
    const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
    const Owner owner = unit.current_test_info() != nullptr    ? Owner::kTest
                        : unit.current_test_suite() != nullptr ? Owner::kSuite
                                                               : Owner::kProgram;
    base::MutexLock lock(&mu_);
    made_.push_back({std::move(dir), owner});
  }

  void OnTestEnd(const ::testing::TestInfo& test) override {
    Finish(Owner::kTest, !test.result()->Failed());
  }
  void OnTestSuiteEnd(const ::testing::TestSuite& suite) override {
    Finish(Owner::kSuite, !suite.Failed());
  }
  void OnTestProgramEnd(const ::testing::UnitTest& unit) override {
    Finish(Owner::kProgram, !unit.Failed());
  }

 private:
  void Finish(Owner owner, bool passed) {
    std::vector<std::string> done;
    {
      base::MutexLock lock(&mu_);
      for (auto it = made_.begin(); it != made_.end();) {
        if (it->owner != owner) {
          ++it;
          continue;
        }
        done.push_back(std::move(it->dir));
        it = made_.erase(it);
      }
    }
    for (const std::string& dir : done) {
      if (!passed) {
        fprintf(stderr, "kept the scratch folder %s of a failed test\n", dir.c_str());
        continue;
      }
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  }

  base::Mutex mu_;
  std::vector<Made> made_ ABSL_GUARDED_BY(mu_);
};

ScratchDirRemover& Remover() {
  // Owned by gtest's listener list once appended (which deletes it at exit).
  static ScratchDirRemover* const remover = [] {
    auto* r = new ScratchDirRemover;
    ::testing::UnitTest::GetInstance()->listeners().Append(r);
    return r;
  }();
  return *remover;
}

}  // namespace

std::string ScratchDir(const std::string& name) {
  std::string dir = (fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid())))
                        .lexically_normal()
                        .string();
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  Remover().Add(dir);
  return dir;
}

}  // namespace hl::testing
