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

absl::Status PriorStore::Write(const WriteBatch& batch) {
  HL_RETURN_IF_ERROR(CheckWritable());
  const uint64_t v = batch.version != 0 ? batch.version : version();
  std::vector<RawEntry> entries;
  entries.reserve(batch.size());
  HL_RETURN_IF_ERROR(AppendEntries<ModelKind>(batch.models, v, &entries));
  HL_RETURN_IF_ERROR(AppendEntries<PairwiseKind>(batch.pairwise, v, &entries));
  HL_RETURN_IF_ERROR(AppendEntries<ChainsKind>(batch.chains, v, &entries));
  HL_RETURN_IF_ERROR(AppendEntries<HyperKind>(batch.hyper, v, &entries));
  HL_RETURN_IF_ERROR(AppendEntries<WallKind>(batch.walls, v, &entries));
  return WriteRaw(entries);
}

absl::Status PriorStore::PutModel(const scene::Model& model) {
  return Put<ModelKind>(absl::MakeConstSpan(&model, 1));
}

absl::Status PriorStore::PutModels(absl::Span<const scene::Model> models) {
  return Put<ModelKind>(models);
}

absl::Status PriorStore::PutPairwise(const priors::PairwisePriors& pairwise) {
  return Put<PairwiseKind>(absl::MakeConstSpan(&pairwise, 1));
}

absl::Status PriorStore::PutChains(const priors::PatternChains& chains) {
  return Put<ChainsKind>(absl::MakeConstSpan(&chains, 1));
}

absl::Status PriorStore::PutWall(const priors::WallPriors& wall) {
  return Put<WallKind>(absl::MakeConstSpan(&wall, 1));
}

absl::Status PriorStore::PutHyper(const priors::HyperRelation& relation) {
  const uint64_t current = version();
  if (relation.prior_version > current) {
    // A version being learned, not yet published: it is written by learning alone, complete.
    return absl::FailedPreconditionError(
        absl::StrCat("hyper-relation: prior version ", relation.prior_version,
                     " is not published (the store serves ", current, ")"));
  }
  if (relation.prior_version != 0 && relation.prior_version < current) {
    // Generated against a version no longer served (and deleted once the new one is): the rooms
    // that wait for it find it missing under the current version and have it generated again.
    return absl::OkStatus();
  }
  return Put<HyperKind>(absl::MakeConstSpan(&relation, 1), current);
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> PriorStore::GetSecondaries(
    absl::string_view dominant) const {
  const std::string prefix = internal::DominantPrefix(version(), dominant);
  auto out = std::make_shared<std::vector<std::string>>();
  HL_RETURN_IF_ERROR(
      ScanRaw(PairwiseKind::kName, prefix, true, [&](absl::string_view key, absl::string_view) {
        out->emplace_back(internal::SecondaryOf(key, prefix.size()));
        return absl::OkStatus();
      }));
  return std::shared_ptr<const std::vector<std::string>>(std::move(out));
}

absl::StatusOr<StoreStats> PriorStore::Stats() const {
  StoreStats stats;
  HL_ASSIGN_OR_RETURN(stats.meta, GetMeta());
  HL_RETURN_IF_ERROR(Visit<ModelKind>("", [&](const scene::Model&) {
    ++stats.models;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(Visit<PairwiseKind>("", [&](const priors::PairwisePriors& p) {
    ++stats.pairwise;
    stats.pairwise_samples += p.poses.size();
    stats.pairs.push_back(
        {p.dominant, p.secondary, static_cast<uint32_t>(p.poses.size()), p.samples_removed});
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(Visit<ChainsKind>("", [&](const priors::PatternChains&) {
    ++stats.chains;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(Visit<HyperKind>("", [&](const priors::HyperRelation&) {
    ++stats.hyper;
    return absl::OkStatus();
  }));
  HL_RETURN_IF_ERROR(Visit<WallKind>("", [&](const priors::WallPriors&) {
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

absl::Status CheckPublished(const PriorStore& store, absl::string_view path) {
  if (store.version() != 0) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat(
      "prior store '", path, "': no prior version is published (no `hyperlayout learn` or ",
      "`hyperlayout priors import` into it finished); run one, then start again"));
}

}  // namespace hl::store
