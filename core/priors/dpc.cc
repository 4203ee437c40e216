#include "core/priors/dpc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/priors/internal/dpc_internal.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace hl::priors {
namespace internal {

std::vector<Point4> ToPoints(absl::Span<const RelativePose> poses) {
  std::vector<Point4> points(poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    points[i] = {poses[i].x, poses[i].y, poses[i].z, geometry::WrapAngle(poses[i].theta)};
  }
  return points;
}

void RankByDensity(const std::vector<uint32_t>& rho, std::vector<uint32_t>* rank,
                   std::vector<uint32_t>* order) {
  const size_t k = rho.size();
  order->resize(k);
  std::iota(order->begin(), order->end(), 0u);
  std::stable_sort(order->begin(), order->end(),
                   [&](uint32_t a, uint32_t b) { return rho[a] > rho[b]; });
  rank->resize(k);
  for (size_t pos = 0; pos < k; ++pos) (*rank)[(*order)[pos]] = static_cast<uint32_t>(pos);
}

double FarthestDistance(const std::vector<Point4>& points, uint32_t k, double w_theta) {
  double best = 0;
  for (const Point4& p : points) best = std::max(best, Distance4(points[k], p, w_theta));
  return best;
}

}  // namespace internal

namespace {

using internal::Distance4;
using internal::Point4;

// Index of unordered pair (i, j), i < j, in row-major upper-triangle order.
size_t PairIndex(size_t i, size_t j, size_t k) { return i * (2 * k - i - 1) / 2 + (j - i - 1); }

// Exact path: all K (K-1) / 2 distances.
void RunDpcExact(const std::vector<Point4>& points, const DpcOptions& options, DpcResult* result) {
  const size_t k = points.size();
  const double w = options.w_theta;
  const size_t m = k * (k - 1) / 2;
  std::vector<double> distances(m);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, k - 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      double* row = distances.data() + PairIndex(i, i + 1, k);
      for (size_t j = i + 1; j < k; ++j) row[j - i - 1] = Distance4(points[i], points[j], w);
    }
  });
  const double wanted = std::ceil(options.dc_quantile * static_cast<double>(m));
  const size_t position = std::clamp<size_t>(wanted < 1 ? 1 : static_cast<size_t>(wanted), 1, m);
  std::nth_element(distances.begin(), distances.begin() + (position - 1), distances.end());
  double d_c = distances[position - 1];
  if (d_c == 0) {
    double smallest = std::numeric_limits<double>::infinity();
    for (double d : distances) {
      if (d > 0) smallest = std::min(smallest, d);
    }
    d_c = std::isfinite(smallest) ? smallest : 0;
  }
  distances = {};
  result->d_c = d_c;

  tbb::parallel_for(tbb::blocked_range<size_t>(0, k), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      uint32_t count = 0;
      for (size_t j = 0; j < k; ++j) {
        if (j != i && Distance4(points[i], points[j], w) <= d_c) ++count;
      }
      result->rho[i] = count;
    }
  });

  std::vector<uint32_t> rank, order;
  internal::RankByDensity(result->rho, &rank, &order);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, k), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (rank[i] == 0) {
        result->delta[i] = internal::FarthestDistance(points, static_cast<uint32_t>(i), w);
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      for (size_t j = 0; j < k; ++j) {
        if (rank[j] < rank[i]) best = std::min(best, Distance4(points[i], points[j], w));
      }
      result->delta[i] = best;
    }
  });
}

}  // namespace

double PoseDistance(const RelativePose& a, const RelativePose& b, double w_theta) {
  const Point4 pa{a.x, a.y, a.z, geometry::WrapAngle(a.theta)};
  const Point4 pb{b.x, b.y, b.z, geometry::WrapAngle(b.theta)};
  return Distance4(pa, pb, w_theta);
}

DpcResult RunDpc(absl::Span<const RelativePose> samples, const DpcOptions& options) {
  const size_t k = samples.size();
  DpcResult result;
  result.rho.assign(k, 0);
  result.delta.assign(k, 0);
  result.noise.assign(k, 0);
  result.kept = k;
  result.exact = k <= options.exact_max_samples;
  if (k < 2) return result;

  const std::vector<Point4> points = internal::ToPoints(samples);
  if (result.exact) {
    RunDpcExact(points, options, &result);
  } else {
    internal::RunDpcGrid(points, options, &result);
  }

  result.rho_min = options.rho_min >= 0 ? options.rho_min
                                        : std::max(2.0, 0.02 * static_cast<double>(k));
  result.delta_min = options.delta_min >= 0 ? options.delta_min : 2 * result.d_c;
  result.removed = 0;
  for (size_t i = 0; i < k; ++i) {
    const bool noise = static_cast<double>(result.rho[i]) < result.rho_min &&
                       result.delta[i] > result.delta_min;
    result.noise[i] = noise ? 1 : 0;
    result.removed += noise ? 1 : 0;
  }
  result.kept = k - result.removed;
  return result;
}

PairwisePriors DenoisePairwise(const PairwisePriors& raw, const DpcOptions& options) {
  const DpcResult dpc = RunDpc(raw.poses, options);
  PairwisePriors out;
  out.dominant = raw.dominant;
  out.secondary = raw.secondary;
  out.poses.reserve(dpc.kept);
  for (size_t i = 0; i < raw.poses.size(); ++i) {
    if (!dpc.noise[i]) out.poses.push_back(raw.poses[i]);
  }
  out.samples_kept = static_cast<uint32_t>(out.poses.size());
  out.samples_removed = raw.samples_removed + static_cast<uint32_t>(dpc.removed);
  return out;
}

}  // namespace hl::priors
