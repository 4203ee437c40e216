// Grid-based DPC for large K (design 3.2: "above 4096 samples"). Only d_c is estimated; given d_c,
// rho and delta are exact: the grid only decides which samples are compared.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include "absl/container/flat_hash_map.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/priors/internal/dpc_internal.h"
#include "tbb/blocked_range.h"

namespace hl::priors::internal {
namespace {

// Rings searched for delta before falling back to a scan of every higher-ranked sample.
constexpr int kMaxRing = 2;

struct CellKey {
  int32_t x, y, z, t;
  friend bool operator==(const CellKey&, const CellKey&) = default;
  friend bool operator<(const CellKey& a, const CellKey& b) {
    return std::tie(a.x, a.y, a.z, a.t) < std::tie(b.x, b.y, b.z, b.t);
  }
  template <typename H>
  friend H AbslHashValue(H h, const CellKey& k) {
    return H::combine(std::move(h), k.x, k.y, k.z, k.t);
  }
};

// The 4D grid: cells of side >= `cell` along x, y, z, and along the periodic angle axis
// (w_theta * t, period 2 pi w_theta) `theta_cells` cells of equal side >= `cell`.
class Grid {
 public:
  Grid(const std::vector<Point4>& points, double cell, double w_theta) {
    inv_cell_ = 1 / cell;
    const double period = 2 * geometry::kPi * w_theta;
    theta_cells_ = std::max<int32_t>(1, static_cast<int32_t>(std::floor(period / cell)));
    inv_theta_cell_ = theta_cells_ > 1 ? theta_cells_ / period : 0;
    w_theta_ = w_theta;

    keys_.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) keys_[i] = KeyOf(points[i]);
    sorted_.resize(points.size());
    std::iota(sorted_.begin(), sorted_.end(), 0u);
    std::stable_sort(sorted_.begin(), sorted_.end(),
                     [&](uint32_t a, uint32_t b) { return keys_[a] < keys_[b]; });
    for (size_t pos = 0; pos < sorted_.size();) {
      size_t end = pos;
      while (end < sorted_.size() && keys_[sorted_[end]] == keys_[sorted_[pos]]) ++end;
      cells_.emplace(keys_[sorted_[pos]], static_cast<uint32_t>(starts_.size()));
      starts_.push_back(static_cast<uint32_t>(pos));
      cell_keys_.push_back(keys_[sorted_[pos]]);
      pos = end;
    }
    starts_.push_back(static_cast<uint32_t>(sorted_.size()));

    // Angle offsets in order of increasing |offset|, each residue once (a small theta_cells_ wraps
    // onto itself), so that a cell is visited in exactly one ring.
    std::vector<int32_t> seen;
    for (int32_t magnitude = 0; magnitude <= kMaxRing; ++magnitude) {
      for (int32_t sign : {1, -1}) {
        const int32_t offset = sign * magnitude;
        const int32_t residue = ((offset % theta_cells_) + theta_cells_) % theta_cells_;
        if (std::find(seen.begin(), seen.end(), residue) != seen.end()) continue;
        seen.push_back(residue);
        theta_offsets_.push_back(offset);
        if (magnitude == 0) break;
      }
    }
  }

  size_t cell_count() const { return cell_keys_.size(); }
  const CellKey& cell_key(size_t c) const { return cell_keys_[c]; }
  const CellKey& key(uint32_t point) const { return keys_[point]; }

  // Calls fn(point index) for every point of every cell in ring `ring` around `center` (cells
  // whose Chebyshev offset, angle offset taken modulo the period, is exactly `ring`).
  template <typename Fn>
  void ForRing(const CellKey& center, int32_t ring, Fn&& fn) const {
    for (int32_t ot : theta_offsets_) {
      const int32_t at = std::abs(ot);
      if (at > ring) continue;
      const int32_t t = ((center.t + ot) % theta_cells_ + theta_cells_) % theta_cells_;
      for (int32_t ox = -ring; ox <= ring; ++ox) {
        for (int32_t oy = -ring; oy <= ring; ++oy) {
          for (int32_t oz = -ring; oz <= ring; ++oz) {
            const int32_t chebyshev = std::max({std::abs(ox), std::abs(oy), std::abs(oz), at});
            if (chebyshev != ring) continue;
            auto it = cells_.find(CellKey{center.x + ox, center.y + oy, center.z + oz, t});
            if (it == cells_.end()) continue;
            for (uint32_t pos = starts_[it->second]; pos < starts_[it->second + 1]; ++pos) {
              fn(sorted_[pos]);
            }
          }
        }
      }
    }
  }

  // Points of cell c (by cell index).
  template <typename Fn>
  void ForCell(size_t c, Fn&& fn) const {
    for (uint32_t pos = starts_[c]; pos < starts_[c + 1]; ++pos) fn(sorted_[pos]);
  }

 private:
  CellKey KeyOf(const Point4& p) const {
    auto axis = [&](double v) { return static_cast<int32_t>(std::floor(v * inv_cell_)); };
    int32_t t = 0;
    if (theta_cells_ > 1) {
      t = static_cast<int32_t>(std::floor((p.t + geometry::kPi) * w_theta_ * inv_theta_cell_));
      t = std::clamp(t, 0, theta_cells_ - 1);
    }
    return {axis(p.x), axis(p.y), axis(p.z), t};
  }

  double inv_cell_ = 0;
  double inv_theta_cell_ = 0;
  double w_theta_ = 0;
  int32_t theta_cells_ = 1;
  std::vector<CellKey> keys_;
  std::vector<uint32_t> sorted_;  // point indices grouped by cell
  std::vector<uint32_t> starts_;  // cell c holds sorted_[starts_[c] .. starts_[c+1])
  std::vector<CellKey> cell_keys_;
  absl::flat_hash_map<CellKey, uint32_t> cells_;
  std::vector<int32_t> theta_offsets_;
};

double EstimateCutoff(const std::vector<Point4>& points, const DpcOptions& options) {
  const size_t k = points.size();
  const size_t pairs = std::max<size_t>(1, options.dc_sample_pairs);
  base::Rng rng(base::HashCombine(options.seed, 0x6470635f6463ULL));
  std::vector<double> distances(pairs);
  for (size_t s = 0; s < pairs; ++s) {
    const uint64_t i = rng.Below(k);
    uint64_t j = rng.Below(k - 1);
    if (j >= i) ++j;
    distances[s] = Distance4(points[i], points[j], options.w_theta);
  }
  const size_t position = CutoffPosition(k, pairs, options);
  std::nth_element(distances.begin(), distances.begin() + (position - 1), distances.end());
  double d_c = distances[position - 1];
  if (d_c == 0) {
    double smallest = std::numeric_limits<double>::infinity();
    for (double d : distances) {
      if (d > 0) smallest = std::min(smallest, d);
    }
    d_c = std::isfinite(smallest) ? smallest : 0;
  }
  return d_c;
}

}  // namespace

void RunDpcGrid(const std::vector<Point4>& points, const DpcOptions& options, DpcResult* result) {
  const size_t k = points.size();
  const double w = options.w_theta;
  const double d_c = EstimateCutoff(points, options);
  result->d_c = d_c;
  // Slightly larger than d_c so that rounding in floor() cannot push two samples within d_c more
  // than one cell apart; any positive side works when d_c is 0 (all samples identical).
  const double cell = d_c > 0 ? d_c * (1 + 1e-9) : 1.0;
  const Grid grid(points, cell, w);

  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, grid.cell_count()),
                        [&](const tbb::blocked_range<size_t>& r) {
                          std::vector<uint32_t> near;
                          for (size_t c = r.begin(); c != r.end(); ++c) {
                            near.clear();
                            const CellKey& key = grid.cell_key(c);
                            grid.ForRing(key, 0, [&](uint32_t j) { near.push_back(j); });
                            grid.ForRing(key, 1, [&](uint32_t j) { near.push_back(j); });
                            grid.ForCell(c, [&](uint32_t i) {
                              uint32_t count = 0;
                              for (uint32_t j : near) {
                                if (j != i && Distance4(points[i], points[j], w) <= d_c) ++count;
                              }
                              result->rho[i] = count;
                            });
                          }
                        });

  std::vector<uint32_t> rank, order;
  RankByDensity(result->rho, &rank, &order);
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, k), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      if (rank[i] == 0) {
        result->delta[i] = FarthestDistance(points, static_cast<uint32_t>(i), w);
        continue;
      }
      double best = std::numeric_limits<double>::infinity();
      auto consider = [&](uint32_t j) {
        if (rank[j] < rank[i]) best = std::min(best, Distance4(points[i], points[j], w));
      };
      bool done = false;
      for (int32_t ring = 0; ring <= kMaxRing && !done; ++ring) {
        grid.ForRing(grid.key(static_cast<uint32_t>(i)), ring, consider);
        // Every sample outside rings 0..ring is farther than ring * cell.
        done = best <= ring * cell;
      }
      if (!done) {
        for (uint32_t pos = 0; pos < rank[i]; ++pos) consider(order[pos]);
      }
      result->delta[i] = best;
    }
  });
}

}  // namespace hl::priors::internal
