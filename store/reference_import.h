// Loading priors that were not learnt here (the reference system's prior folder, read by
// core/formats) into a prior store as a new version, the same way PublishLearnedPriors does.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/priors/dpc.h"
#include "core/priors/pattern_chains.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "store/prior_store.h"

namespace hl::store {

struct ImportOptions {
  // false: every imported sample is a prior, as it is. true: DPC runs on each pair and imported
  // chains and hyper-relations are re-indexed onto the kept samples (entries that used a removed
  // sample drop it; a hyper-prior that used one is dropped).
  bool denoise = false;
  priors::DpcOptions dpc;
  // Pairs without an imported chain file get pattern chains built here (design 3.3), so identical
  // copies can be placed; false imports only what the folder has.
  bool build_missing_chains = true;
  priors::ChainOptions chain;
  uint64_t seed = 0;          // seeds DPC sampling and built chains, per pair as in learning
  std::string learn_params;   // stored in meta
  std::string corpus_digest;  // stored in meta (e.g. the source folder)
};

// What the reader produced, in core types. Each entry names the file it came from for messages.
struct ImportInput {
  std::vector<priors::PairwisePriors> pairwise;
  std::vector<std::string> pairwise_files;  // parallel to pairwise ("104.json")
  std::vector<priors::PatternChains> chains;
  std::vector<std::string> chains_files;
  std::vector<priors::HyperRelation> hyper;
  std::vector<std::string> hyper_files;
};

struct ImportReport {
  StoreMeta meta;
  size_t models = 0;
  size_t pairwise = 0;  // pairs imported
  size_t samples = 0;   // samples read, of imported pairs
  size_t samples_kept = 0;
  size_t samples_removed = 0;  // by --denoise
  size_t chains_imported = 0;
  size_t chains_built = 0;
  size_t hyper = 0;
  size_t skipped = 0;                // entries left out
  std::vector<absl::Status> errors;  // one InvalidArgument per skipped entry, naming file and entry
};

// Checks every entry against `catalog` (dominant and secondaries must be models of it; chain and
// hyper indices must address the pair's samples), skips and reports the bad ones, writes the rest
// and the catalog under a freshly allocated version and publishes it. Errors: the store's.
[[nodiscard]] absl::StatusOr<ImportReport> ImportPriors(PriorStore& store,
                                                        const scene::ModelCatalog& catalog,
                                                        const ImportInput& input,
                                                        const ImportOptions& options);

}  // namespace hl::store
