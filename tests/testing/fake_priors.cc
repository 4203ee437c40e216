#include "tests/testing/fake_priors.h"

#include <algorithm>

namespace hl::testing {

void FakePriors::AddModel(scene::Model model) {
  std::string id = model.id;
  models_[id] = std::make_shared<const scene::Model>(std::move(model));
}

void FakePriors::AddPairwise(const std::string& dominant, const std::string& secondary,
                             std::vector<scene::Transform> poses) {
  auto p = std::make_shared<priors::PairwisePriors>();
  p->dominant = dominant;
  p->secondary = secondary;
  p->poses = std::move(poses);
  p->samples_kept = static_cast<uint32_t>(p->poses.size());
  pairwise_[{dominant, secondary}] = p;
  auto& list = secondaries_[dominant];
  if (list == nullptr) list = std::make_shared<std::vector<std::string>>();
  if (std::find(list->begin(), list->end(), secondary) == list->end()) list->push_back(secondary);
  std::sort(list->begin(), list->end());
}

void FakePriors::AddChains(const std::string& dominant, const std::string& secondary,
                           std::vector<std::vector<uint32_t>> chains) {
  auto c = std::make_shared<priors::PatternChains>();
  c->dominant = dominant;
  c->secondary = secondary;
  c->chains = std::move(chains);
  chains_[{dominant, secondary}] = c;
}

void FakePriors::AddHyper(priors::HyperRelation relation) {
  std::string key = relation.key.Encode();
  hyper_[key] = std::make_shared<const priors::HyperRelation>(std::move(relation));
}

void FakePriors::AddWall(const std::string& model, std::vector<priors::WallSample> samples) {
  auto w = std::make_shared<priors::WallPriors>();
  w->model = model;
  w->samples = std::move(samples);
  wall_[model] = w;
}

absl::StatusOr<std::shared_ptr<const scene::Model>> FakePriors::GetModel(
    absl::string_view id) const {
  auto it = models_.find(std::string(id));
  return it == models_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> FakePriors::GetSecondaries(
    absl::string_view dominant) const {
  auto it = secondaries_.find(std::string(dominant));
  if (it == secondaries_.end()) return std::shared_ptr<const std::vector<std::string>>();
  return std::shared_ptr<const std::vector<std::string>>(it->second);
}

absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> FakePriors::GetPairwise(
    absl::string_view dominant, absl::string_view secondary) const {
  auto it = pairwise_.find({std::string(dominant), std::string(secondary)});
  return it == pairwise_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::PatternChains>> FakePriors::GetChains(
    absl::string_view dominant, absl::string_view secondary) const {
  auto it = chains_.find({std::string(dominant), std::string(secondary)});
  return it == chains_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> FakePriors::GetHyper(
    const priors::HyperKey& key) const {
  ++hyper_reads_;
  auto it = hyper_.find(key.Encode());
  return it == hyper_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::WallPriors>> FakePriors::GetWall(
    absl::string_view dominant) const {
  auto it = wall_.find(std::string(dominant));
  return it == wall_.end() ? nullptr : it->second;
}

}  // namespace hl::testing
