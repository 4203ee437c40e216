// The readers and the learner use the Env they are handed: its files and its clock, not the
// operating system's.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/base/env.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "core/priors/learn.h"

namespace hl::formats {
namespace {

const std::string kDemo = std::string(HL_TEST_DATA_DIR) + "/reference/scenes/demo.json";
const std::string kModels = std::string(HL_TEST_DATA_DIR) + "/reference/models.json";

// Files in a map; a clock that advances 250 ms per reading. Single-threaded tests only.
class FakeEnv : public base::Env {
 public:
  std::map<std::string, std::string> files;
  int reads = 0;

  absl::StatusOr<std::string> ReadFile(const std::string& path) override {
    ++reads;
    auto it = files.find(path);
    if (it == files.end()) return absl::NotFoundError(absl::StrCat("no file '", path, "'"));
    return it->second;
  }
  absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents) override {
    files[path] = std::string(contents);
    return absl::OkStatus();
  }
  absl::StatusOr<std::vector<std::string>> ListJsonFiles(const std::string& dir,
                                                         size_t max_files) override {
    std::vector<std::string> out;
    for (const auto& [path, text] : files) {
      if (path.rfind(dir + "/", 0) == 0) out.push_back(path);
    }
    return out;
  }
  absl::StatusOr<bool> IsDirectory(const std::string& path) override {
    return files.count(path) == 0;
  }
  absl::Status CreateDirectories(const std::string& dir) override { return absl::OkStatus(); }
  int64_t NowMicros() override { return now_us_ += 250000; }

 private:
  int64_t now_us_ = 0;
};

TEST(EnvUseTest, ReadersReadTheFilesOfTheEnvTheyAreHanded) {
  FakeEnv env;
  absl::StatusOr<std::string> demo = base::Env::Default()->ReadFile(kDemo);
  absl::StatusOr<std::string> models = base::Env::Default()->ReadFile(kModels);
  ASSERT_TRUE(demo.ok() && models.ok());
  env.files["/virtual/rooms/demo.json"] = *demo;
  env.files["/virtual/models.json"] = *models;

  absl::StatusOr<SkScene> scene = ReadSkFile("/virtual/rooms/demo.json", &env);
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->file_name, "demo.json");
  EXPECT_FALSE(scene->rooms.empty());
  absl::StatusOr<CatalogReadResult> catalog = ReadModelCatalog("/virtual/models.json", &env);
  ASSERT_TRUE(catalog.ok()) << catalog.status();
  EXPECT_GT(catalog->catalog.size(), 0u);
  EXPECT_EQ(env.reads, 2);
  // The operating system has no such files: the reads went to the fake.
  EXPECT_FALSE(ReadSkFile("/virtual/rooms/demo.json").ok());
  EXPECT_EQ(ReadSkFile("/virtual/rooms/other.json", &env).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(EnvUseTest, TheLearnerTimesItsPhasesOnTheEnvsClock) {
  FakeEnv env;
  absl::StatusOr<SkScene> scene = ReadSkFile(kDemo);
  absl::StatusOr<CatalogReadResult> catalog = ReadModelCatalog(kModels);
  ASSERT_TRUE(scene.ok() && catalog.ok());
  std::vector<scene::Room> rooms;
  for (const auto& room : scene->rooms) {
    if (room.ok()) rooms.push_back(room->room);
  }
  priors::LearnOptions options;
  options.env = &env;
  const priors::LearnedPriors learned = priors::LearnPriors(rooms, catalog->catalog, options);
  // Every reading of the fake clock is 0.25 s after the one before: the total is a multiple of
  // it, and no shorter than the phases together.
  const priors::LearnReport& report = learned.report;
  EXPECT_GT(report.total_s, 0);
  EXPECT_DOUBLE_EQ(report.total_s / 0.25, std::round(report.total_s / 0.25));
  EXPECT_DOUBLE_EQ(report.chains_s, 0.25);
  EXPECT_DOUBLE_EQ(report.wall_s, 0.25);
}

}  // namespace
}  // namespace hl::formats
