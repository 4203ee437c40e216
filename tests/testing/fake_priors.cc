#include "tests/testing/fake_priors.h"

#include <algorithm>

namespace hl::testing {

void FakePriors::AddModel(scene::Model model) { Put<priors::ModelEntry>(std::move(model)); }

void FakePriors::AddPairwise(const std::string& dominant, const std::string& secondary,
                             std::vector<scene::Transform> poses) {
  priors::PairwisePriors p;
  p.dominant = dominant;
  p.secondary = secondary;
  p.poses = std::move(poses);
  p.samples_kept = static_cast<uint32_t>(p.poses.size());
  Put<priors::PairwiseEntry>(std::move(p));
  auto& list = secondaries_[dominant];
  if (list == nullptr) list = std::make_shared<std::vector<std::string>>();
  if (std::find(list->begin(), list->end(), secondary) == list->end()) list->push_back(secondary);
  std::sort(list->begin(), list->end());
}

void FakePriors::AddChains(const std::string& dominant, const std::string& secondary,
                           std::vector<std::vector<uint32_t>> chains) {
  priors::PatternChains c;
  c.dominant = dominant;
  c.secondary = secondary;
  c.chains = std::move(chains);
  Put<priors::ChainsEntry>(std::move(c));
}

void FakePriors::AddHyper(priors::HyperRelation relation) {
  Put<priors::HyperEntry>(std::move(relation));
}

void FakePriors::AddWall(const std::string& model, std::vector<priors::WallSample> samples) {
  priors::WallPriors w;
  w.model = model;
  w.samples = std::move(samples);
  Put<priors::WallEntry>(std::move(w));
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> FakePriors::GetSecondaries(
    absl::string_view dominant) const {
  auto it = secondaries_.find(std::string(dominant));
  if (it == secondaries_.end()) return std::shared_ptr<const std::vector<std::string>>();
  return std::shared_ptr<const std::vector<std::string>>(it->second);
}

}  // namespace hl::testing
