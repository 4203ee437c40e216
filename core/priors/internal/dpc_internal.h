// Shared pieces of the exact and the grid-based DPC paths (core/priors/dpc.h).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/priors/dpc.h"

namespace hl::priors::internal {

// A relative pose as a point of the DPC metric space; t is the pose angle wrapped to (-pi, pi].
struct Point4 {
  double x = 0, y = 0, z = 0, t = 0;
};

std::vector<Point4> ToPoints(absl::Span<const RelativePose> poses);

// Wraps a difference of two angles that are each in (-pi, pi]; bit-identical to
// geometry::WrapAngle on that range.
inline double WrapDifference(double d) {
  if (d > geometry::kPi) return d - 2 * geometry::kPi;
  if (d <= -geometry::kPi) return d + 2 * geometry::kPi;
  return d;
}

inline double Distance4(const Point4& a, const Point4& b, double w_theta) {
  const double dx = a.x - b.x;
  const double dy = a.y - b.y;
  const double dz = a.z - b.z;
  const double dt = w_theta * WrapDifference(a.t - b.t);
  return std::sqrt(dx * dx + dy * dy + dz * dz + dt * dt);
}

// 1-based position of d_c among `pairs` distances ascending, drawn from the K (K-1) / 2 pairs of
// k samples (all of them in exact mode): ceil(dc_quantile * pairs), raised to the position at
// which the samples have min_mean_neighbours neighbours on average, clamped to [1, pairs].
size_t CutoffPosition(size_t k, size_t pairs, const DpcOptions& options);

// rank[k] = position of sample k in the order "rho descending, index ascending"; order is the
// inverse permutation (order[0] is the top-ranked sample).
void RankByDensity(const std::vector<uint32_t>& rho, std::vector<uint32_t>* rank,
                   std::vector<uint32_t>* order);

// Largest distance from sample k to any sample: the delta of the top-ranked sample.
double FarthestDistance(const std::vector<Point4>& points, uint32_t k, double w_theta);

// Approximate path (K > exact_max_samples): fills d_c, rho and delta of `result` (already sized).
// d_c is estimated from sampled pairs; rho and delta are then exact for that d_c, found through a
// 4D grid of cells of side d_c over (x, y, z, w_theta * t) with t periodic.
void RunDpcGrid(const std::vector<Point4>& points, const DpcOptions& options, DpcResult* result);

}  // namespace hl::priors::internal
