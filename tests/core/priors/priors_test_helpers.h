// Pose samples for the priors tests: clusters of poses drawn around a centre.
#pragma once

#include <vector>

#include "core/base/random.h"
#include "core/priors/prior_types.h"

namespace hl::priors::testing {

// A standard normal deviate (Box-Muller) from `rng`.
double Normal(base::Rng& rng);

// `count` poses drawn around `center` with per-axis standard deviation `sigma` (angle too).
std::vector<RelativePose> GaussianCluster(base::Rng& rng, const RelativePose& center, double sigma,
                                          size_t count);

}  // namespace hl::priors::testing
