#include "core/priors/hyper_relation.h"

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/scene_builders.h"

namespace hl::priors {
namespace {

using geometry::kPi;
using ::hl::testing::MakeModel;
using scene::Tier;
using ::testing::HasSubstr;

// A 1.4 m x 0.7 m desk with: chairs in front (z = 0.6) at x = -0.3, 0, 0.3 (neighbours overlap)
// and tucked half under it (z = 0.3) at x = +-0.3; a rug under everything; a laptop on the desk
// at x = -0.3, 0, 0.3 (z = 0.2, overlapping the tucked chairs' footprints) ; a lamp on the desk
// at x = -0.55, 0.55, 0.3 (the last within 5 cm of the laptop at 0 and overlapping it at 0.3).
class HyperRelationTest : public ::testing::Test {
 protected:
  HyperRelationTest() {
    catalog_.Add(MakeModel("desk", "desk", {1.4, 0.75, 0.7}, Tier::kFloor, true));
    catalog_.Add(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
    catalog_.Add(MakeModel("rug", "rug", {2.0, 0.01, 1.6}, Tier::kRug));
    catalog_.Add(MakeModel("laptop", "laptop", {0.35, 0.03, 0.25}, Tier::kSurface));
    catalog_.Add(MakeModel("lamp", "lamp", {0.2, 0.4, 0.2}, Tier::kSurface));
    catalog_.Add(MakeModel("sofa", "sofa", {2.0, 0.8, 0.9}));
    Add("chair", {{-0.3, 0, 0.6, kPi},
                  {0, 0, 0.6, kPi},
                  {0.3, 0, 0.6, kPi},
                  {-0.3, 0, 0.3, kPi},
                  {0.3, 0, 0.3, kPi}});
    Add("rug", {{0, 0, 0.3, 0}, {0.1, 0, 0.35, 0}});
    Add("laptop", {{-0.3, 0.75, 0.2, 0}, {0, 0.75, 0.2, 0}, {0.3, 0.75, 0.2, 0}});
    Add("lamp", {{-0.55, 0.75, 0, 0}, {0.55, 0.75, 0, 0}, {0.3, 0.75, 0.2, 0}});
  }

  void Add(const std::string& secondary, std::vector<RelativePose> poses) {
    PairwisePriors p;
    p.dominant = "desk";
    p.secondary = secondary;
    p.poses = std::move(poses);
    p.samples_kept = static_cast<uint32_t>(p.poses.size());
    pairwise_.push_back(std::move(p));
  }

  const PairwisePriors& Pairwise(const std::string& secondary) const {
    for (const PairwisePriors& p : pairwise_) {
      if (p.secondary == secondary) return p;
    }
    ADD_FAILURE() << "no priors for " << secondary;
    return pairwise_.front();
  }

  geometry::Obb FootprintOf(const std::string& member, uint32_t index) const {
    return scene::Footprint(catalog_.Find(member)->bbox, {1, 1, 1}, Pairwise(member).poses[index]);
  }

  absl::StatusOr<HyperRelation> Generate(const HyperKey& key, uint64_t seed) const {
    return GenerateHyperRelation(key, pairwise_, catalog_, /*prior_version=*/7, HyperOptions{},
                                 seed);
  }

  scene::ModelCatalog catalog_;
  std::vector<PairwisePriors> pairwise_;
};

const HyperKey kDeskKey = HyperKey::Make("desk", {"rug", "laptop", "chair", "lamp", "chair"});

TEST_F(HyperRelationTest, NoSameTierOverlapsWhileTiersMayOverlap) {
  ASSERT_THAT(kDeskKey.secondaries,
              ::testing::ElementsAre("chair", "chair", "lamp", "laptop", "rug"));
  absl::StatusOr<HyperRelation> relation = Generate(kDeskKey, 1);
  ASSERT_TRUE(relation.ok()) << relation.status();
  EXPECT_EQ(relation->key, kDeskKey);
  EXPECT_EQ(relation->prior_version, 7u);
  ASSERT_FALSE(relation->priors.empty());

  const double gap = HyperOptions{}.gap_m;
  bool rug_under_chair = false, laptop_over_chair = false;
  for (const std::vector<uint32_t>& h : relation->priors) {
    ASSERT_EQ(h.size(), kDeskKey.secondaries.size());
    for (size_t m = 0; m < h.size(); ++m) {
      ASSERT_LT(h[m], Pairwise(kDeskKey.secondaries[m]).poses.size());
    }
    EXPECT_LT(h[0], h[1]) << "copies take distinct priors, sorted";
    for (size_t a = 0; a < h.size(); ++a) {
      for (size_t b = a + 1; b < h.size(); ++b) {
        const std::string& ma = kDeskKey.secondaries[a];
        const std::string& mb = kDeskKey.secondaries[b];
        const bool overlap =
            geometry::Overlaps(FootprintOf(ma, h[a]), FootprintOf(mb, h[b]), gap - 1e-9);
        if (catalog_.Find(ma)->tier == catalog_.Find(mb)->tier) {
          EXPECT_FALSE(overlap) << ma << "[" << h[a] << "] vs " << mb << "[" << h[b] << "]";
        }
        if (overlap && ma == "chair" && mb == "rug") rug_under_chair = true;
        if (overlap && ma == "chair" && mb == "laptop") laptop_over_chair = true;
      }
    }
  }
  EXPECT_TRUE(rug_under_chair);
  EXPECT_TRUE(laptop_over_chair);
  // Two chairs fit only at x = -0.3 and 0.3 (in front or tucked, not both on one side): the pairs
  // {0,2}, {0,4}, {3,2}, {3,4}. The lamp at 0.3 (index 2) never joins the laptop at 0 or 0.3.
  for (const std::vector<uint32_t>& h : relation->priors) {
    const std::pair<uint32_t, uint32_t> chairs{h[0], h[1]};
    EXPECT_TRUE(chairs == std::make_pair(0u, 2u) || chairs == std::make_pair(0u, 4u) ||
                chairs == std::make_pair(2u, 3u) || chairs == std::make_pair(3u, 4u))
        << h[0] << "," << h[1];
    if (h[2] == 2) {
      EXPECT_EQ(h[3], 0u);
    }
  }
}

TEST_F(HyperRelationTest, ResultIsSortedUniqueAndDeterministic) {
  absl::StatusOr<HyperRelation> a = Generate(kDeskKey, 5);
  absl::StatusOr<HyperRelation> b = Generate(kDeskKey, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->priors, b->priors);
  EXPECT_TRUE(std::is_sorted(a->priors.begin(), a->priors.end()));
  EXPECT_EQ(std::adjacent_find(a->priors.begin(), a->priors.end()), a->priors.end());
  // 64 attempts over a small space find several distinct hyper-priors.
  EXPECT_GT(a->priors.size(), 4u);
}

TEST_F(HyperRelationTest, MultisetThatDoesNotFitGivesAnEmptyRelation) {
  // Three chairs: only two of the five chair priors can coexist.
  absl::StatusOr<HyperRelation> r =
      Generate(HyperKey::Make("desk", {"chair", "chair", "chair"}), 3);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->priors.empty());
}

TEST_F(HyperRelationTest, MissingPairwisePriorsIsNotFoundNamingKeyAndMember) {
  const HyperKey key = HyperKey::Make("desk", {"chair", "sofa"});
  absl::StatusOr<HyperRelation> r = Generate(key, 1);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr(key.Encode()));
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("'sofa'"));
  EXPECT_EQ(Generate(HyperKey::Make("desk", {"chair", "unicorn"}), 1).status().code(),
            absl::StatusCode::kNotFound);
}

TEST_F(HyperRelationTest, RejectsBadKeys) {
  EXPECT_EQ(Generate(HyperKey{"desk", {"rug", "chair"}}, 1).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Generate(HyperKey{"desk", {}}, 1).status().code(), absl::StatusCode::kInvalidArgument);
}

// A PriorSource over this fixture's vectors.
class VectorSource : public PriorSource {
 public:
  VectorSource(const scene::ModelCatalog& catalog, const std::vector<PairwisePriors>& pairwise)
      : catalog_(catalog) {
    for (const PairwisePriors& p : pairwise) {
      pairwise_[p.dominant + "|" + p.secondary] = std::make_shared<PairwisePriors>(p);
    }
  }
  uint64_t version() const override { return 11; }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view id) const override {
    const scene::Model* m = catalog_.Find(id);
    return m ? std::make_shared<scene::Model>(*m) : nullptr;
  }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view) const override {
    return absl::UnimplementedError("not used");
  }
  absl::StatusOr<std::shared_ptr<const PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override {
    auto it = pairwise_.find(std::string(dominant) + "|" + std::string(secondary));
    if (it == pairwise_.end()) return nullptr;
    return it->second;
  }
  absl::StatusOr<std::shared_ptr<const PatternChains>> GetChains(absl::string_view,
                                                                 absl::string_view) const override {
    return nullptr;
  }
  absl::StatusOr<std::shared_ptr<const HyperRelation>> GetHyper(const HyperKey&) const override {
    return nullptr;
  }
  absl::StatusOr<std::shared_ptr<const WallPriors>> GetWall(absl::string_view) const override {
    return nullptr;
  }

 private:
  const scene::ModelCatalog& catalog_;
  std::map<std::string, std::shared_ptr<const PairwisePriors>> pairwise_;
};

TEST_F(HyperRelationTest, PriorSourceOverloadMatchesDirectInputs) {
  const VectorSource source(catalog_, pairwise_);
  absl::StatusOr<HyperRelation> via_source =
      GenerateHyperRelation(kDeskKey, source, HyperOptions{}, 21);
  absl::StatusOr<HyperRelation> direct = Generate(kDeskKey, 21);
  ASSERT_TRUE(via_source.ok()) << via_source.status();
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ(via_source->priors, direct->priors);
  EXPECT_EQ(via_source->prior_version, 11u);
  EXPECT_EQ(
      GenerateHyperRelation(HyperKey::Make("desk", {"chair", "sofa"}), source, HyperOptions{}, 1)
          .status()
          .code(),
      absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hl::priors
