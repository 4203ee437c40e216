#include "core/formats/reference_priors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

#include "core/geometry/geometry.h"

namespace hl::formats {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The project's fixture in the reference system's pos-orient-3 format (tests/data/README.md).
const std::string kPriorDir = std::string(HL_TEST_DATA_DIR) + "/reference/priors/pos-orient-3";

TEST(ReferencePriorsTest, ReadsTheReferenceFolder) {
  ASSERT_TRUE(fs::is_regular_file(kPriorDir + "/101.json"))
      << "missing test data file " << kPriorDir << "/101.json";
  absl::StatusOr<ReferencePriors> priors = ReadReferencePriors(kPriorDir);
  ASSERT_TRUE(priors.ok()) << priors.status();
  EXPECT_TRUE(priors->errors.empty()) << priors->errors.front();
  EXPECT_EQ(priors->skipped, 0);
  std::set<std::string> dominants;
  size_t samples = 0;
  const priors::PairwisePriors* p111 = nullptr;
  for (const auto& p : priors->pairwise) {
    dominants.insert(p.dominant);
    samples += p.poses.size();
    EXPECT_EQ(p.samples_kept, p.poses.size());
    if (p.dominant == "101" && p.secondary == "111") p111 = &p;
  }
  // Two desks and a TV stand, with 7, 5 and 4 secondaries (tests/data/generate_fixtures.py).
  EXPECT_EQ(dominants, (std::set<std::string>{"101", "102", "103"}));
  EXPECT_EQ(priors->pairwise.size(), 7u + 5u + 4u);
  ASSERT_NE(p111, nullptr);
  EXPECT_EQ(p111->poses.size(), 1200u);
  EXPECT_EQ(samples, 4900u + 4100u + 2920u);
  // The one pattern chain file: 60 pairs of side-by-side chairs, then 40 single chairs.
  ASSERT_EQ(priors->chains.size(), 1u);
  EXPECT_EQ(priors->chains[0].dominant, "101");
  EXPECT_EQ(priors->chains[0].secondary, "111");
  ASSERT_EQ(priors->chains[0].chains.size(), 100u);
  EXPECT_EQ(priors->chains[0].chains[0].size(), 2u);
  EXPECT_EQ(priors->chains[0].chains[99].size(), 1u);
  EXPECT_EQ(priors->chains[0].Capacity(), 2u);
  // A sample of the chair in front of the desk, turned to face it.
  size_t in_front = 0;
  for (const auto& pose : p111->poses) {
    if (pose.z > 0.5 && pose.z < 0.75 && std::abs(std::abs(pose.theta) - geometry::kPi) < 0.3)
      ++in_front;
  }
  EXPECT_GT(in_front, 1000u);
  // Sorted by (dominant, secondary).
  for (size_t i = 1; i < priors->pairwise.size(); ++i) {
    EXPECT_LE(std::tie(priors->pairwise[i - 1].dominant, priors->pairwise[i - 1].secondary),
              std::tie(priors->pairwise[i].dominant, priors->pairwise[i].secondary));
  }
}

class ReferencePriorsBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hl_ref_priors_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "hyper");
    Write("d-1.json", R"({"s1": [[0, 0, 1, 0], [1, 2, 3], [0, NaN, 0, 0], [0.5, 0, 2, 3.0]],
                          "s2": [[1, 0, 0, 1.5]], "s-3": "oops"})");
    Write("d-1-s1.json", "[[0, 1], [5], [1], []]");
    Write("zz-unknown.json", "[[0]]");
    Write("broken.json", "{\"a\": [[0, 0");
    Write("hyper/d-1-s1_s2.json", R"([{"s1": [0, 1], "s2": [0]}, {"s2": [0], "s1": [1, 0]},
                                     {"s1": [0], "s2": [0]}, {"s9": [0]}, {"s1": [0, 1], "s2": [4]}])");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  fs::path dir_;
};

TEST_F(ReferencePriorsBadInputTest, BadEntriesAreNamedAndSkipped) {
  absl::StatusOr<ReferencePriors> priors = ReadReferencePriors(dir_.string());
  ASSERT_TRUE(priors.ok()) << priors.status();
  // Pairwise: s1 keeps 2 of 4 samples, s2 its one; "s-3" is not a list.
  ASSERT_EQ(priors->pairwise.size(), 2u);
  EXPECT_EQ(priors->pairwise[0].dominant, "d-1");
  EXPECT_EQ(priors->pairwise[0].secondary, "s1");
  ASSERT_EQ(priors->pairwise[0].poses.size(), 2u);
  EXPECT_DOUBLE_EQ(priors->pairwise[0].poses[1].z, 2.0);
  EXPECT_DOUBLE_EQ(priors->pairwise[0].poses[1].theta, 3.0);
  // Chains: the file name splits at the second '-' (model ids may hold '-').
  ASSERT_EQ(priors->chains.size(), 1u);
  EXPECT_EQ(priors->chains[0].dominant, "d-1");
  EXPECT_EQ(priors->chains[0].chains, (std::vector<std::vector<uint32_t>>{{0, 1}, {1}}));
  EXPECT_EQ(priors->chains[0].Capacity(), 2u);
  // Hyper: two good hyper-priors (member order in the file does not matter).
  ASSERT_EQ(priors->hyper.size(), 1u);
  EXPECT_EQ(priors->hyper[0].key.Encode(), "d-1|s1,s1,s2");
  EXPECT_EQ(priors->hyper[0].priors, (std::vector<std::vector<uint32_t>>{{0, 1, 0}, {1, 0, 0}}));

  auto has_error = [&](const std::string& a, const std::string& b) {
    for (const absl::Status& s : priors->errors) {
      const std::string m(s.message());
      if (s.code() == absl::StatusCode::kInvalidArgument && m.find(a) != std::string::npos &&
          m.find(b) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has_error("file 'd-1.json': secondary 's1': sample 1", "[x, y, z, theta]"));
  EXPECT_TRUE(has_error("file 'd-1.json': secondary 's1': sample 2", "finite"));
  EXPECT_TRUE(has_error("file 'd-1.json': secondary 's-3'", "not a list"));
  EXPECT_TRUE(has_error("file 'd-1-s1.json': chain 1", "out of range"));
  EXPECT_TRUE(has_error("file 'd-1-s1.json': chain 3", "empty"));
  EXPECT_TRUE(has_error("file 'zz-unknown.json'", "unknown model id"));
  EXPECT_TRUE(has_error("file 'broken.json'", "invalid JSON"));
  EXPECT_TRUE(has_error("file 'hyper/d-1-s1_s2.json': hyper-prior 2", "differ"));
  EXPECT_TRUE(has_error("file 'hyper/d-1-s1_s2.json': hyper-prior 3", "unknown secondary 's9'"));
  EXPECT_TRUE(has_error("file 'hyper/d-1-s1_s2.json': hyper-prior 4", "out of range"));
  EXPECT_EQ(priors->errors.size(), 10u);
  EXPECT_EQ(priors->skipped, 10);
}

TEST(ReferencePriorsTest, MissingFolderIsNotFound) {
  EXPECT_EQ(ReadReferencePriors("/nonexistent/priors").status().code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hl::formats
