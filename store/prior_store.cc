#include "store/prior_store.h"

#include <algorithm>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"

namespace hl::store {

void WriteBatch::Clear() {
  models.clear();
  pairwise.clear();
  chains.clear();
  hyper.clear();
  walls.clear();
}

absl::Status PriorStore::PutModel(const scene::Model& model) {
  return PutModels(absl::MakeConstSpan(&model, 1));
}

absl::Status PriorStore::PutModels(absl::Span<const scene::Model> models) {
  WriteBatch batch;
  batch.models.assign(models.begin(), models.end());
  return Write(batch);
}

absl::Status PriorStore::PutPairwise(const priors::PairwisePriors& pairwise) {
  WriteBatch batch;
  batch.pairwise.push_back(pairwise);
  return Write(batch);
}

absl::Status PriorStore::PutChains(const priors::PatternChains& chains) {
  WriteBatch batch;
  batch.chains.push_back(chains);
  return Write(batch);
}

absl::Status PriorStore::PutWall(const priors::WallPriors& wall) {
  WriteBatch batch;
  batch.walls.push_back(wall);
  return Write(batch);
}

absl::Status PriorStore::PutHyper(const priors::HyperRelation& relation) {
  WriteBatch batch;
  batch.version = relation.prior_version;
  batch.hyper.push_back(relation);
  return Write(batch);
}

absl::StatusOr<StoreStats> PriorStore::Stats() const {
  StoreStats stats;
  HL_ASSIGN_OR_RETURN(stats.meta, GetMeta());
  HL_RETURN_IF_ERROR(VisitModels([&](const scene::Model&) {
    ++stats.models;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(VisitPairwise("", [&](const priors::PairwisePriors& p) {
    ++stats.pairwise;
    stats.pairwise_samples += p.poses.size();
    stats.pairs.push_back(
        {p.dominant, p.secondary, static_cast<uint32_t>(p.poses.size()), p.samples_removed});
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(VisitChains("", [&](const priors::PatternChains&) {
    ++stats.chains;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(VisitHyper("", [&](const priors::HyperRelation&) {
    ++stats.hyper;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(VisitWalls("", [&](const priors::WallPriors&) {
    ++stats.wall;
    return absl::OkStatus();
  }));
  return stats;
}

absl::StatusOr<priors::HyperRelation> CanonicalHyperRelation(
    const priors::HyperRelation& relation) {
  const auto& secondaries = relation.key.secondaries;
  const size_t n = secondaries.size();
  for (size_t i = 0; i < relation.priors.size(); ++i) {
    if (relation.priors[i].size() != n) {
      return absl::InvalidArgumentError(absl::StrCat("hyper '", relation.key.Encode(), "': priors[",
                                                     i, "]: ", relation.priors[i].size(),
                                                     " indices for ", n, " secondaries"));
    }
  }
  if (std::is_sorted(secondaries.begin(), secondaries.end())) return relation;
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return secondaries[a] < secondaries[b]; });
  priors::HyperRelation out;
  out.key.dominant = relation.key.dominant;
  out.prior_version = relation.prior_version;
  out.key.secondaries.reserve(n);
  for (size_t i : order) out.key.secondaries.push_back(secondaries[i]);
  out.priors.reserve(relation.priors.size());
  for (const auto& prior : relation.priors) {
    std::vector<uint32_t> permuted;
    permuted.reserve(n);
    for (size_t i : order) permuted.push_back(prior[i]);
    out.priors.push_back(std::move(permuted));
  }
  return out;
}

}  // namespace hl::store
