// The learning pipeline (paper section 4): corpus rooms -> denoised pairwise priors, pattern chains
// and wall priors, ready for the prior store. Hyper-relations are not learnt here: they are
// generated on demand per key (hyper_relation.h).
//
// LearnPriors is a pure function; thread-safe. It uses TBB internally and its output is identical
// whatever the number of threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/base/env.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

struct LearnOptions {
  double max_pair_distance_m = 3.0;  // pair objects whose centres are this close. [m]
  uint32_t min_support = 5;          // drop model pairs seen fewer times. [samples]
  double w_theta = 1.0;              // angle weight of the DPC distance. [m/rad]
  double rho_min = -1;               // DPC noise density threshold. <0: max(2, 2 % of K). [samples]
  double delta_min = -1;             // DPC noise distance threshold. <0: 2 d_c. [m]
  double min_mean_neighbours = 2.0;  // DPC small-K floor of d_c (DpcOptions). [samples]
  double chain_gap_m = 0.05;         // clearance between copies in a pattern chain. [m]
  size_t max_wall_samples = 256;     // per dominant model; 0 keeps all. [samples]
  uint64_t seed = 0;                 // seeds DPC pair sampling, chains and wall subsampling
  base::Env* env = base::Env::Default();  // the clock of LearnReport's phase times; not owned
};

struct LearnReport {
  size_t rooms = 0;                      // rooms given
  size_t rooms_invalid = 0;              // rejected by scene::ValidateRoom and skipped
  std::vector<std::string> room_errors;  // the first 16 validation messages
  size_t objects = 0;                    // objects of the valid rooms
  size_t objects_unknown_model = 0;      // skipped: model not in the catalog
  size_t object_pairs = 0;               // samples extracted before support filtering
  size_t model_pairs_seen = 0;
  size_t model_pairs_below_support = 0;
  size_t model_pairs_all_noise = 0;  // DPC removed every sample: no prior left
  size_t pairs = 0;                  // pairwise priors learnt
  size_t samples = 0;                // samples entering DPC
  size_t samples_kept = 0;
  size_t samples_removed = 0;
  size_t chains = 0;  // pattern chains over all pairs
  size_t wall_priors = 0;
  size_t wall_samples = 0;
  // Wall-clock time per phase. [s]
  double validate_s = 0;
  double extract_s = 0;
  double denoise_s = 0;
  double chains_s = 0;
  double wall_s = 0;
  double total_s = 0;
};

struct LearnedPriors {
  std::vector<PairwisePriors> pairwise;  // sorted by (dominant, secondary)
  std::vector<PatternChains> chains;     // one per pairwise entry, same order
  std::vector<WallPriors> wall;          // sorted by model id
  LearnReport report;
};

// Learns from `rooms` with models from `catalog`. Invalid rooms are skipped and reported (one bad
// room never stops the rest); objects of unknown models are skipped and counted. Pair (a, b) uses
// seed HashCombine(options.seed, HashString("a|b")) for DPC sampling and pattern chains.
LearnedPriors LearnPriors(absl::Span<const scene::Room> rooms, const scene::ModelCatalog& catalog,
                          const LearnOptions& options);

}  // namespace hl::priors
