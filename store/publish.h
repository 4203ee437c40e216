// Writing a learning run's output into a prior store as a new version.
//
// Version scheme: each run gets PriorStore::AllocateVersion() (1 + the highest version ever
// reserved), writes the catalog, pairwise priors, pattern chains and wall priors under it in
// batches, and publishes it last with PutMeta. Readers switch from the previous version to the new
// one at that single write; a run that fails half-way leaves the previous version serving and its
// partial entries unreachable (the next run's publication deletes them with every older version:
// a store serves only its current version). Hyper-relations start empty in every version
// (generated on demand).
#pragma once

#include <cstddef>
#include <string>

#include "absl/status/statusor.h"
#include "core/priors/learn.h"
#include "core/scene/scene.h"
#include "store/prior_store.h"

namespace hl::store {

struct PublishOptions {
  // Entries per WriteBatch; a batch is also flushed once its poses exceed max_batch_poses, so a few
  // huge pairs do not build one enormous batch. [entries], [poses]
  size_t batch_entries = 512;
  size_t max_batch_poses = 200000;
  std::string learn_params;   // stored in meta (e.g. DescribeLearnOptions)
  std::string corpus_digest;  // stored in meta
};

struct PublishReport {
  StoreMeta meta;  // what was published
  size_t models = 0, pairwise = 0, chains = 0, walls = 0, batches = 0;
};

// Writes `catalog` (every model) and `learned` under a freshly allocated version and publishes it.
// Errors: the store's (InvalidArgument naming the entry for bad values; nothing is published then).
[[nodiscard]] absl::StatusOr<PublishReport> PublishLearnedPriors(
    PriorStore& store, const priors::LearnedPriors& learned, const scene::ModelCatalog& catalog,
    const PublishOptions& options = {});

// "max_pair_distance_m=3 min_support=5 ..." with every LearnOptions field, for meta.
std::string DescribeLearnOptions(const priors::LearnOptions& options);

}  // namespace hl::store
