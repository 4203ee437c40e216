#include "core/priors/dpc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "core/base/parallel.h"
#include "core/priors/internal/dpc_internal.h"
#include "tbb/blocked_range.h"
#include "tbb/enumerable_thread_specific.h"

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

size_t CutoffPosition(size_t k, size_t pairs, const DpcOptions& options) {
  const double all_pairs = static_cast<double>(k) * static_cast<double>(k - 1) / 2;
  const double share = static_cast<double>(pairs) / all_pairs;
  const double by_quantile = std::ceil(options.dc_quantile * static_cast<double>(pairs));
  // Mean rho = 2 (pairs within d_c) / K.
  const double by_density =
      std::ceil(std::max(0.0, options.min_mean_neighbours) * static_cast<double>(k) / 2 * share);
  const double wanted = std::max({1.0, by_quantile, by_density});
  return std::min(pairs, static_cast<size_t>(wanted));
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

// Calls fn(i, j, d) for every pair i < j, rows spread over TBB tasks.
template <typename Fn>
void ForEachPair(const std::vector<Point4>& points, double w, Fn&& fn) {
  const size_t k = points.size();
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, k - 1),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            for (size_t j = i + 1; j < k; ++j)
                              fn(i, j, Distance4(points[i], points[j], w));
                          }
                        });
}

// The position-th smallest (1-based) of all pair distances, exactly. Selection runs on the
// distances rounded to float (half the memory of doubles; rounding is monotonic), then a second
// pass picks the exact double among those that round to the selected float.
double ExactPairQuantile(const std::vector<Point4>& points, double w, size_t position) {
  const size_t k = points.size();
  const size_t m = k * (k - 1) / 2;
  std::vector<float> rounded(m);
  ForEachPair(points, w, [&](size_t i, size_t j, double d) {
    rounded[PairIndex(i, j, k)] = static_cast<float>(d);
  });
  std::nth_element(rounded.begin(), rounded.begin() + (position - 1), rounded.end());
  const float selected = rounded[position - 1];
  rounded = {};
  tbb::enumerable_thread_specific<std::pair<size_t, std::vector<double>>> local;
  ForEachPair(points, w, [&](size_t, size_t, double d) {
    const float f = static_cast<float>(d);
    if (f < selected) {
      ++local.local().first;
    } else if (f == selected) {
      local.local().second.push_back(d);
    }
  });
  size_t below = 0;
  std::vector<double> ties;
  for (auto& [count, values] : local) {
    below += count;
    ties.insert(ties.end(), values.begin(), values.end());
  }
  std::sort(ties.begin(), ties.end());
  return ties[position - 1 - below];
}

// Exact path over all K (K-1) / 2 pairs. rho and delta are accumulated per thread over the upper
// triangle and combined with + and min, which do not depend on the order, so the result is the
// same for any thread count.
void RunDpcExact(const std::vector<Point4>& points, const DpcOptions& options, DpcResult* result) {
  const size_t k = points.size();
  const double w = options.w_theta;
  const size_t m = k * (k - 1) / 2;
  double d_c = ExactPairQuantile(points, w, internal::CutoffPosition(k, m, options));
  if (d_c == 0) {
    tbb::enumerable_thread_specific<double> smallest(std::numeric_limits<double>::infinity());
    ForEachPair(points, w, [&](size_t, size_t, double d) {
      if (d > 0) smallest.local() = std::min(smallest.local(), d);
    });
    const double s = smallest.combine([](double a, double b) { return std::min(a, b); });
    d_c = std::isfinite(s) ? s : 0;
  }
  result->d_c = d_c;

  tbb::enumerable_thread_specific<std::vector<uint32_t>> local_rho(
      [k] { return std::vector<uint32_t>(k, 0); });
  ForEachPair(points, w, [&](size_t i, size_t j, double d) {
    if (d <= d_c) {
      std::vector<uint32_t>& rho = local_rho.local();
      ++rho[i];
      ++rho[j];
    }
  });
  for (const std::vector<uint32_t>& part : local_rho) {
    for (size_t i = 0; i < k; ++i) result->rho[i] += part[i];
  }

  std::vector<uint32_t> rank, order;
  internal::RankByDensity(result->rho, &rank, &order);
  const double inf = std::numeric_limits<double>::infinity();
  tbb::enumerable_thread_specific<std::vector<double>> local_delta(
      [k, inf] { return std::vector<double>(k, inf); });
  ForEachPair(points, w, [&](size_t i, size_t j, double d) {
    // Ranks are distinct: exactly one of the two outranks the other.
    const size_t lower = rank[j] < rank[i] ? i : j;
    std::vector<double>& delta = local_delta.local();
    delta[lower] = std::min(delta[lower], d);
  });
  std::fill(result->delta.begin(), result->delta.end(), inf);
  for (const std::vector<double>& part : local_delta) {
    for (size_t i = 0; i < k; ++i) result->delta[i] = std::min(result->delta[i], part[i]);
  }
  result->delta[order[0]] = internal::FarthestDistance(points, order[0], w);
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

  result.rho_min =
      options.rho_min >= 0 ? options.rho_min : std::max(2.0, 0.02 * static_cast<double>(k));
  result.delta_min = options.delta_min >= 0 ? options.delta_min : 2 * result.d_c;
  result.removed = 0;
  for (size_t i = 0; i < k; ++i) {
    const bool noise =
        static_cast<double>(result.rho[i]) < result.rho_min && result.delta[i] > result.delta_min;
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
