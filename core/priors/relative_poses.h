// Relative-pose extraction (paper section 4.1, design 3.1): every dominant object of a corpus room
// and every other object near it give one sample of the other's pose in the dominant's frame.
//
// Pure functions; thread-safe. Work is spread over rooms with TBB and merged in room order, so the
// output does not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/types/span.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

struct RelativePoseOptions {
  // Objects whose centres (transform origins, on the floor plane) are farther apart are not a
  // pair. [m]
  double max_pair_distance_m = 3.0;
  // (dominant model, secondary model) pairs seen fewer times are dropped. [samples]
  uint32_t min_support = 5;
};

struct RelativePoseStats {
  size_t rooms = 0;
  size_t objects = 0;
  size_t objects_unknown_model = 0;  // model id not in the catalog: skipped
  size_t object_pairs = 0;           // ordered (dominant object, other object) pairs within range
  size_t model_pairs = 0;            // distinct (dominant model, secondary model) pairs seen
  size_t model_pairs_below_support = 0;
};

struct RelativePoseSet {
  // Raw samples per model pair with at least min_support samples, sorted by (dominant, secondary);
  // within a pair, samples are in room order, then object order. samples_removed is 0.
  std::vector<PairwisePriors> pairs;
  RelativePoseStats stats;
};

// The pose of `secondary` in `dominant`'s frame: p = R(-theta_a) (p_b - p_a) / s_a per axis,
// theta = wrap(theta_b - theta_a).
RelativePose RelativePoseOf(const scene::Object& dominant, const scene::Object& secondary);

// Extracts samples from `rooms`. Each room is used as given (callers validate first); an object
// whose model the catalog does not know is skipped and counted.
RelativePoseSet ExtractRelativePoses(absl::Span<const scene::Room* const> rooms,
                                     const scene::ModelCatalog& catalog,
                                     const RelativePoseOptions& options);
RelativePoseSet ExtractRelativePoses(absl::Span<const scene::Room> rooms,
                                     const scene::ModelCatalog& catalog,
                                     const RelativePoseOptions& options);

}  // namespace hl::priors
