// Density peak clustering (Rodriguez & Laio, Science 2014) used as the paper's noise filter for
// pairwise priors (paper section 4.1, design 3.2). A relative pose is noise when it lies in a
// sparse region (low rho) far from any denser sample (high delta); every other sample, cluster
// centre or ordinary point, stays a prior.
//
// Pure functions over value types; safe to call from many threads at once (each call may use TBB
// internally and its result does not depend on the number of threads).
#pragma once

#include <cstdint>
#include <vector>

#include "absl/types/span.h"
#include "core/priors/prior_types.h"

namespace hl::priors {

struct DpcOptions {
  // Weight of the wrapped angle difference in the pose distance. [m/rad]
  double w_theta = 1.0;
  // d_c is this quantile of all pairwise distances taken in ascending order (the paper's
  // "0.015 K^2-th" distance). [fraction]
  double dc_quantile = 0.015;
  // Small-K floor: d_c is at least the distance at which samples have this many neighbours on
  // average (mean rho), the floor of rho_min's default. The quantile alone gives mean rho =
  // 0.015 (K - 1), under 2 for K < 135, where nearly every sample would look isolated and be
  // removed; from K = 135 on the paper's rule applies unchanged. 0: the quantile alone. [samples]
  double min_mean_neighbours = 2.0;
  // A sample can be noise only when rho < rho_min. <0: max(2, 2 % of K). [samples]
  double rho_min = -1;
  // A sample can be noise only when delta > delta_min. <0: 2 d_c. [m]
  double delta_min = -1;
  // Up to this many samples everything is computed exactly (all K (K-1) / 2 distances); above, d_c
  // comes from `dc_sample_pairs` random pairs and rho/delta from a 4D grid. [samples]
  size_t exact_max_samples = 4096;
  // Random pairs used to estimate d_c in approximate mode. [pairs]
  size_t dc_sample_pairs = 1'000'000;
  // Seeds the pair sampling of approximate mode (exact mode uses no randomness).
  uint64_t seed = 0;
};

// Everything DPC computes for one set of K samples; indices follow the input order.
struct DpcResult {
  double d_c = 0;              // cutoff distance [m]
  double rho_min = 0;          // the thresholds actually used
  double delta_min = 0;        // [m]
  std::vector<uint32_t> rho;   // rho_k = number of other samples within d_c (d <= d_c)
  std::vector<double> delta;   // distance to the nearest sample of higher rank [m]
  std::vector<uint8_t> noise;  // 1 when rho_k < rho_min and delta_k > delta_min
  size_t kept = 0;
  size_t removed = 0;
  bool exact = true;  // false when the approximate path (K > exact_max_samples) was taken
};

// The pose distance of design 3.2: sqrt(dx^2 + dy^2 + dz^2 + (w_theta * wrap(dtheta))^2).
double PoseDistance(const RelativePose& a, const RelativePose& b, double w_theta);

// Runs DPC over `samples`.
//
// d_c: over the M = K (K-1) / 2 unordered pairs sorted ascending, the distance at 1-based position
//   max(ceil(dc_quantile * M), ceil(min_mean_neighbours * K / 2)), clamped to [1, M] (the
//   approximate path takes the same shares of its sampled pairs). Should that distance be 0 (more
//   than that share of the pairs are exact duplicates), d_c is the smallest positive distance
//   instead, so that the density of the distinct samples stays defined.
// Rank: sample j outranks k when rho_j > rho_k, or rho_j == rho_k and j < k (the order of the
//   original DPC code's stable sort by decreasing rho). delta_k is the distance to the nearest
//   sample that outranks k; for the top-ranked sample it is its largest distance to any sample.
// K < 2: d_c = 0, every rho and delta is 0 and nothing is noise.
DpcResult RunDpc(absl::Span<const RelativePose> samples, const DpcOptions& options);

// Returns `raw` with DPC noise removed: poses keep their relative order, samples_kept is the new
// size and samples_removed grows by the number removed.
PairwisePriors DenoisePairwise(const PairwisePriors& raw, const DpcOptions& options);

}  // namespace hl::priors
