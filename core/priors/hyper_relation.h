// Hyper-relations (paper section 4.3, design 3.4): joint priors for a dominant and a definite
// multiset of secondaries, sampled recursively from the pairwise priors with tier-aware collision
// filtering. Used by the layout engine and by the cluster's hyper-relation generation tasks.
//
// Pure functions; thread-safe (the PriorSource must be, as its contract says). The result depends
// only on the key, the priors and the seed.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

struct HyperOptions {
  // Recursive sampling attempts; each success is one hyper-prior before de-duplication.
  int hyper_attempts = 64;
  // Clearance kept between the footprints of two members on the same tier (the pattern chains'
  // chain_gap_m, so that both agree on what a collision is). [m]
  double gap_m = 0.05;
};

// One attempt: members of key.secondaries are placed in a random order; each takes a prior drawn
// uniformly from its remaining candidates, and every unplaced member on the same tier loses the
// candidates whose footprint (model AABB at scale 1 at the pose) comes within gap_m of it, and a
// copy of the same model also loses that very prior index. Rugs, floor furniture, surface objects,
// wall and ceiling objects only collide within their own tier. A member left without candidates
// fails the attempt. Nothing is tested against the dominant's footprint: the pairwise priors come
// from real layouts that already avoid it (and a seat tucked under a table is intended).
//
// The result's priors are canonical and sorted: indices of copies of one model (adjacent in the
// sorted key) are sorted ascending, duplicates are removed, and the list is sorted
// lexicographically. An empty list means no attempt succeeded (the multiset does not fit).
// Draws from Rng(seed) only.
//
// Errors: InvalidArgument for an empty or unsorted key or hyper_attempts < 1; NotFound naming the
// key and the member when a member's model or its pairwise priors with the dominant are missing
// (or hold no pose).
[[nodiscard]] absl::StatusOr<HyperRelation> GenerateHyperRelation(const HyperKey& key,
                                                                  const PriorSource& source,
                                                                  const HyperOptions& options,
                                                                  uint64_t seed);

// Same, with the priors given directly: `pairwise` is searched for (key.dominant, member) entries,
// models come from `catalog`, and `prior_version` is stored in the result.
[[nodiscard]] absl::StatusOr<HyperRelation> GenerateHyperRelation(
    const HyperKey& key, absl::Span<const PairwisePriors> pairwise,
    const scene::ModelCatalog& catalog, uint64_t prior_version, const HyperOptions& options,
    uint64_t seed);

}  // namespace hl::priors
