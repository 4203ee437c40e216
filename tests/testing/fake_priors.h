// A prior source the tests fill by hand, so that a layout test states the exact priors it needs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/priors/prior_source.h"
#include "core/scene/scene.h"

namespace hl::testing {

// A PriorSource over maps filled by the test. Filled before use, then read-only (thread-safe
// reads).
class FakePriors : public priors::PriorSource {
 public:
  void AddModel(scene::Model model);
  void AddPairwise(const std::string& dominant, const std::string& secondary,
                   std::vector<scene::Transform> poses);
  void AddChains(const std::string& dominant, const std::string& secondary,
                 std::vector<std::vector<uint32_t>> chains);
  void AddHyper(priors::HyperRelation relation);
  void AddWall(const std::string& model, std::vector<priors::WallSample> samples);
  int hyper_reads() const { return hyper_reads_; }

  uint64_t version() const override { return 1; }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(absl::string_view id) const override;
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override;
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const override;

 private:
  using Pair = std::pair<std::string, std::string>;
  std::map<std::string, std::shared_ptr<const scene::Model>> models_;
  std::map<std::string, std::shared_ptr<std::vector<std::string>>> secondaries_;
  std::map<Pair, std::shared_ptr<const priors::PairwisePriors>> pairwise_;
  std::map<Pair, std::shared_ptr<const priors::PatternChains>> chains_;
  std::map<std::string, std::shared_ptr<const priors::HyperRelation>> hyper_;
  std::map<std::string, std::shared_ptr<const priors::WallPriors>> wall_;
  mutable int hyper_reads_ = 0;  // single-threaded tests only
};

}  // namespace hl::testing
