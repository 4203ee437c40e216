#include "core/priors/hyper_relation.h"

#include <algorithm>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "core/priors/internal/prior_footprint.h"

namespace hl::priors {
namespace {

// The priors of one distinct secondary model of the key.
struct MemberPriors {
  const scene::Model* model = nullptr;
  const PairwisePriors* pairwise = nullptr;
};

// Secondaries of one hyper-relation, at most: a generation's work grows with their count times
// their poses, and no group of a room holds more (a key naming more comes from a broken peer).
constexpr size_t kMaxHyperSecondaries = 256;

absl::Status ValidateKey(const HyperKey& key, const HyperOptions& options) {
  if (key.secondaries.empty()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("hyper-relation '%s': secondaries: empty", key.Encode()));
  }
  if (key.secondaries.size() > kMaxHyperSecondaries) {
    return absl::InvalidArgumentError(
        absl::StrFormat("hyper-relation of dominant '%s': secondaries: %d exceeds the limit of %d",
                        key.dominant.substr(0, 256), key.secondaries.size(), kMaxHyperSecondaries));
  }
  if (!std::is_sorted(key.secondaries.begin(), key.secondaries.end())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("hyper-relation '%s': secondaries: not sorted", key.Encode()));
  }
  if (options.hyper_attempts < 1) {
    return absl::InvalidArgumentError(absl::StrFormat("hyper-relation '%s': hyper_attempts: %d < 1",
                                                      key.Encode(), options.hyper_attempts));
  }
  return absl::OkStatus();
}

absl::Status MissingPairwise(const HyperKey& key, absl::string_view member) {
  return absl::NotFoundError(absl::StrFormat(
      "hyper-relation '%s': no pairwise priors for secondary '%s' with dominant '%s'", key.Encode(),
      member, key.dominant));
}

absl::Status MissingModel(const HyperKey& key, absl::string_view member) {
  return absl::NotFoundError(
      absl::StrFormat("hyper-relation '%s': unknown model '%s'", key.Encode(), member));
}

// `distinct[d]` holds the priors of the d-th distinct model of the (sorted) key.
HyperRelation Generate(const HyperKey& key, const std::vector<MemberPriors>& distinct,
                       uint64_t prior_version, const HyperOptions& options, uint64_t seed) {
  const size_t n = key.secondaries.size();
  // member -> distinct model index; equal models are adjacent in the sorted key.
  std::vector<size_t> model_of(n);
  for (size_t m = 0, d = 0; m < n; ++m) {
    if (m > 0 && key.secondaries[m] != key.secondaries[m - 1]) ++d;
    model_of[m] = d;
  }
  std::vector<std::vector<internal::PriorFootprint>> footprints(distinct.size());
  std::vector<std::vector<uint32_t>> all_candidates(distinct.size());
  for (size_t d = 0; d < distinct.size(); ++d) {
    const auto& poses = distinct[d].pairwise->poses;
    footprints[d].reserve(poses.size());
    for (const RelativePose& pose : poses) {
      footprints[d].push_back(internal::FootprintAt(*distinct[d].model, pose));
    }
    all_candidates[d].resize(poses.size());
    std::iota(all_candidates[d].begin(), all_candidates[d].end(), 0u);
  }

  base::Rng rng(seed);
  std::set<std::vector<uint32_t>> found;
  std::vector<std::vector<uint32_t>> candidates(n);
  std::vector<size_t> order(n);
  std::vector<uint8_t> placed(n);
  std::vector<uint32_t> prior(n);
  for (int attempt = 0; attempt < options.hyper_attempts; ++attempt) {
    for (size_t m = 0; m < n; ++m) candidates[m] = all_candidates[model_of[m]];
    std::iota(order.begin(), order.end(), size_t{0});
    rng.Shuffle(order);
    std::fill(placed.begin(), placed.end(), 0);
    bool ok = true;
    for (size_t m : order) {
      if (candidates[m].empty()) {
        ok = false;
        break;
      }
      const uint32_t chosen = candidates[m][rng.Below(candidates[m].size())];
      prior[m] = chosen;
      placed[m] = 1;
      const size_t dm = model_of[m];
      const internal::PriorFootprint& here = footprints[dm][chosen];
      const scene::Tier tier = distinct[dm].model->tier;
      for (size_t other = 0; other < n; ++other) {
        if (placed[other]) continue;
        const size_t d_other = model_of[other];
        if (distinct[d_other].model->tier != tier) continue;
        const bool same_model = d_other == dm;
        std::erase_if(candidates[other], [&](uint32_t j) {
          return (same_model && j == chosen) ||
                 internal::Collide(footprints[d_other][j], here, options.gap_m);
        });
      }
    }
    if (!ok) continue;
    // Copies of one model are interchangeable: sort their indices so equal layouts compare equal.
    std::vector<uint32_t> canonical = prior;
    for (size_t begin = 0; begin < n;) {
      size_t end = begin;
      while (end < n && model_of[end] == model_of[begin]) ++end;
      std::sort(canonical.begin() + begin, canonical.begin() + end);
      begin = end;
    }
    found.insert(std::move(canonical));
  }

  HyperRelation relation;
  relation.key = key;
  relation.prior_version = prior_version;
  relation.priors.assign(found.begin(), found.end());
  return relation;
}

}  // namespace

absl::StatusOr<HyperRelation> GenerateHyperRelation(const HyperKey& key,
                                                    absl::Span<const PairwisePriors> pairwise,
                                                    const scene::ModelCatalog& catalog,
                                                    uint64_t prior_version,
                                                    const HyperOptions& options, uint64_t seed) {
  HL_RETURN_IF_ERROR(ValidateKey(key, options));
  std::vector<MemberPriors> distinct;
  for (size_t m = 0; m < key.secondaries.size(); ++m) {
    if (m > 0 && key.secondaries[m] == key.secondaries[m - 1]) continue;
    const std::string& member = key.secondaries[m];
    MemberPriors entry;
    entry.model = catalog.Find(member);
    if (entry.model == nullptr) return MissingModel(key, member);
    for (const PairwisePriors& p : pairwise) {
      if (p.dominant == key.dominant && p.secondary == member) {
        entry.pairwise = &p;
        break;
      }
    }
    if (entry.pairwise == nullptr || entry.pairwise->poses.empty()) {
      return MissingPairwise(key, member);
    }
    distinct.push_back(entry);
  }
  return Generate(key, distinct, prior_version, options, seed);
}

absl::StatusOr<HyperRelation> GenerateHyperRelation(const HyperKey& key, const PriorSource& source,
                                                    const HyperOptions& options, uint64_t seed) {
  HL_RETURN_IF_ERROR(ValidateKey(key, options));
  // Keeps the fetched values alive while Generate reads them.
  std::vector<std::shared_ptr<const scene::Model>> models;
  std::vector<std::shared_ptr<const PairwisePriors>> priors;
  std::vector<MemberPriors> distinct;
  for (size_t m = 0; m < key.secondaries.size(); ++m) {
    if (m > 0 && key.secondaries[m] == key.secondaries[m - 1]) continue;
    const std::string& member = key.secondaries[m];
    HL_ASSIGN_OR_RETURN(std::shared_ptr<const scene::Model> model, source.GetModel(member));
    if (model == nullptr) return MissingModel(key, member);
    HL_ASSIGN_OR_RETURN(std::shared_ptr<const PairwisePriors> pairwise,
                        source.GetPairwise(key.dominant, member));
    if (pairwise == nullptr || pairwise->poses.empty()) return MissingPairwise(key, member);
    distinct.push_back({model.get(), pairwise.get()});
    models.push_back(std::move(model));
    priors.push_back(std::move(pairwise));
  }
  return Generate(key, distinct, source.version(), options, seed);
}

}  // namespace hl::priors
