// Everything one room needs from the prior store, fetched in one go: the worker's fast path (one
// GetRoomPriors RPC per room instead of dozens of point lookups).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/priors/prior_source.h"

namespace hl::store {

// Immutable once built.
struct RoomPriors {
  uint64_t version = 0;
  std::vector<std::string> model_ids;  // the requested models, sorted, duplicates removed
  std::vector<std::shared_ptr<const scene::Model>> models;  // those that exist
  // For every requested model, all its secondaries (sorted), empty when it has none.
  std::vector<std::pair<std::string, std::shared_ptr<const std::vector<std::string>>>> secondaries;
  // Pairwise priors and chains of every ordered pair of requested models that has them.
  std::vector<std::shared_ptr<const priors::PairwisePriors>> pairwise;
  std::vector<std::shared_ptr<const priors::PatternChains>> chains;
  std::vector<std::shared_ptr<const priors::WallPriors>> walls;
  // The requested hyper keys (canonical) and the relations among them that exist.
  std::vector<priors::HyperKey> hyper_keys;
  std::vector<std::shared_ptr<const priors::HyperRelation>> hyper;
};

// Builds the bundle with point lookups on `source` (the store service does this server-side).
[[nodiscard]] absl::StatusOr<RoomPriors> FetchRoomPriors(
    const priors::PriorSource& source, absl::Span<const std::string> model_ids,
    absl::Span<const priors::HyperKey> hyper_keys = {});

}  // namespace hl::store
