// Pre-computed pattern chains (paper section 4.2, design 3.3): for copies of one secondary around
// one dominant, lists of pairwise priors whose footprints do not collide.
//
// Pure functions; thread-safe. Chains are built in parallel (TBB), each from its own seeded
// generator, so the result does not depend on the thread count.
#pragma once

#include <cstdint>

#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

struct ChainOptions {
  // Clearance kept between two copies' footprints. [m]
  double chain_gap_m = 0.05;
};

// One chain per prior index i of `priors`, starting with i: repeatedly appends a prior drawn
// uniformly among those whose footprint (the secondary's model AABB at scale 1 at that pose) keeps
// chain_gap_m from every footprint already in the chain, until none is left. chains[i][0] == i, so
// every prior is used at least once. Chain i draws from Rng(HashCombine(seed, i)).
PatternChains BuildPatternChains(const PairwisePriors& priors, const scene::Model& secondary,
                                 const ChainOptions& options, uint64_t seed);

}  // namespace hl::priors
