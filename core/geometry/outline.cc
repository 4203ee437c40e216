#include "core/geometry/outline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/geometry/internal/boost_geometry.h"

namespace hl::geometry {
namespace {

namespace bg = ::boost::geometry;
using internal::GridMultiPolygon;
using internal::GridPoint;
using internal::GridPolygon;

// Vertices welded on a grid of `weld_m`: the first vertex listed in a cell stands for the cell,
// and a vertex within weld_m of one listed in a neighbouring cell joins that one (copies of a
// vertex that rounding put on either side of a cell border would leave a crack through the floor).
class Welder {
 public:
  explicit Welder(double weld_m) : weld_m_(weld_m) {}

  int Add(Vec2 p) {
    const GridPoint key = Cell(p);
    if (auto it = ids_.find(Key(key)); it != ids_.end()) return it->second;
    int id = -1;
    for (int64_t dx = -1; dx <= 1 && id < 0; ++dx) {
      for (int64_t dz = -1; dz <= 1 && id < 0; ++dz) {
        auto it = ids_.find({key.get<0>() + dx, key.get<1>() + dz});
        if (it != ids_.end() && Distance(vertices_[static_cast<size_t>(it->second)], p) < weld_m_)
          id = it->second;
      }
    }
    if (id < 0) {
      id = static_cast<int>(vertices_.size());
      vertices_.push_back(p);
      cells_.push_back(key);
    }
    ids_.emplace(Key(key), id);
    return id;
  }
  // The vertex standing for `cell`, or -1 when no vertex was listed there.
  int Find(const GridPoint& cell) const {
    auto it = ids_.find(Key(cell));
    return it == ids_.end() ? -1 : it->second;
  }
  const std::vector<Vec2>& vertices() const { return vertices_; }
  const GridPoint& cell(int id) const { return cells_[static_cast<size_t>(id)]; }
  Vec2 CellCentre(const GridPoint& cell) const {
    return {static_cast<double>(cell.get<0>()) * weld_m_,
            static_cast<double>(cell.get<1>()) * weld_m_};
  }

 private:
  GridPoint Cell(Vec2 p) const {
    return {std::llround(p.x / weld_m_), std::llround(p.z / weld_m_)};
  }
  static std::pair<int64_t, int64_t> Key(const GridPoint& c) { return {c.get<0>(), c.get<1>()}; }

  double weld_m_;
  std::vector<Vec2> vertices_;
  std::vector<GridPoint> cells_;
  absl::flat_hash_map<std::pair<int64_t, int64_t>, int> ids_;
};

// Twice the signed area of grid triangle abc (exact: weld-grid coordinates stay far below 2^31).
int64_t GridCross(const GridPoint& a, const GridPoint& b, const GridPoint& c) {
  return (b.get<0>() - a.get<0>()) * (c.get<1>() - a.get<1>()) -
         (b.get<1>() - a.get<1>()) * (c.get<0>() - a.get<0>());
}

// The vertices other than a and b (ids, -1 or int max for none) within weld_m / 2 of segment
// pa pb and strictly between its ends, as (position along it in (0, 1), vertex), in order from pa.
void VerticesOnEdge(const std::vector<Vec2>& verts, Vec2 pa, int a, Vec2 pb, int b, double weld_m,
                    std::vector<std::pair<double, int>>& on_edge) {
  on_edge.clear();
  const Vec2 d = pb - pa;
  const double len2 = Dot(d, d);
  for (int v = 0; v < static_cast<int>(verts.size()); ++v) {
    if (v == a || v == b) continue;
    const Vec2 p = verts[static_cast<size_t>(v)];
    const double s = Dot(p - pa, d) / len2;
    if (s <= 0 || s >= 1) continue;
    if (DistanceToSegment(p, pa, pb) < weld_m / 2) on_edge.push_back({s, v});
  }
  std::sort(on_edge.begin(), on_edge.end());
}

// Boost.Geometry's union of the pieces, pairwise in a balanced tree: neighbouring triangles of a
// mesh are usually listed together, and merging equal-sized pieces keeps each step small.
GridMultiPolygon CascadedUnion(std::vector<GridMultiPolygon> pieces) {
  while (pieces.size() > 1) {
    std::vector<GridMultiPolygon> next;
    next.reserve((pieces.size() + 1) / 2);
    for (size_t i = 0; i + 1 < pieces.size(); i += 2) {
      GridMultiPolygon merged;
      bg::union_(pieces[i], pieces[i + 1], merged);
      next.push_back(std::move(merged));
    }
    if (pieces.size() % 2 == 1) next.push_back(std::move(pieces.back()));
    pieces = std::move(next);
  }
  return pieces.empty() ? GridMultiPolygon{} : std::move(pieces.front());
}

// A piece's outline in world coordinates and the weld ids of its first edge, lower one first.
struct Loop {
  std::vector<Vec2> points;
  std::pair<int, int> first_key;
};

// A piece's outer ring in world coordinates with every welded vertex lying on it (within
// weld_m / 2) inserted again (the union drops collinear ones), rotated to start at the tail of the
// edge with the smallest (lower id, higher id) pair of weld ids.
Loop SplitAndRotate(const GridPolygon::ring_type& ring, const Welder& welder, double weld_m) {
  const std::vector<Vec2>& verts = welder.vertices();
  constexpr int kNone = std::numeric_limits<int>::max();  // a point the union made
  // The ring is closed (its last point repeats the first).
  const size_t n = ring.size() - 1;
  std::vector<std::pair<Vec2, int>> corners(n);
  for (size_t i = 0; i < n; ++i) {
    const int id = welder.Find(ring[i]);
    corners[i] = id >= 0 ? std::pair{verts[static_cast<size_t>(id)], id}
                         : std::pair{welder.CellCentre(ring[i]), kNone};
  }
  std::vector<std::pair<Vec2, int>> split;
  split.reserve(n);
  std::vector<std::pair<double, int>> on_edge;
  for (size_t i = 0; i < n; ++i) {
    const auto [pa, a] = corners[i];
    const auto [pb, b] = corners[(i + 1) % n];
    split.push_back(corners[i]);
    VerticesOnEdge(verts, pa, a, pb, b, weld_m, on_edge);
    for (const auto& [s, v] : on_edge) split.push_back({verts[static_cast<size_t>(v)], v});
  }
  size_t start = 0;
  std::pair<int, int> best{kNone, kNone};
  for (size_t i = 0; i < split.size(); ++i) {
    const int a = split[i].second, b = split[(i + 1) % split.size()].second;
    const std::pair<int, int> key{std::min(a, b), std::max(a, b)};
    if (key < best) {
      best = key;
      start = i;
    }
  }
  Loop loop;
  loop.first_key = best;
  loop.points.reserve(split.size());
  for (size_t k = 0; k < split.size(); ++k) {
    loop.points.push_back(split[(start + k) % split.size()].first);
  }
  return loop;
}

}  // namespace

absl::StatusOr<Polygon> UnionOutline(absl::Span<const std::array<Vec2, 3>> triangles,
                                     double weld_m) {
  if (!std::isfinite(weld_m) || weld_m <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("weld distance ", weld_m, " is not positive"));
  }
  // Grid cells stay within 2^30 of the origin, so that rounding to them and GridCross (products of
  // differences of two cells) cannot overflow.
  const double reach = std::ldexp(weld_m, 30);
  for (size_t i = 0; i < triangles.size(); ++i) {
    for (const Vec2& p : triangles[i]) {
      if (!(std::abs(p.x) <= reach && std::abs(p.z) <= reach)) {
        return absl::InvalidArgumentError(absl::StrCat("triangle ", i, ": vertex (", p.x, ", ", p.z,
                                                       ") is not finite or beyond ", reach,
                                                       " m of the origin"));
      }
    }
  }
  Welder welder(weld_m);
  for (const auto& t : triangles) {
    for (const Vec2& p : t) welder.Add(p);
  }
  const std::vector<Vec2>& verts = welder.vertices();
  std::vector<GridMultiPolygon> pieces;
  pieces.reserve(triangles.size());
  std::vector<std::pair<double, int>> on_edge;
  for (const auto& t : triangles) {
    const std::array<int, 3> v{welder.Add(t[0]), welder.Add(t[1]), welder.Add(t[2])};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;
    const Vec2 p0 = verts[static_cast<size_t>(v[0])];
    const double area =
        Cross(verts[static_cast<size_t>(v[1])] - p0, verts[static_cast<size_t>(v[2])] - p0);
    if (std::abs(area) < weld_m * weld_m) continue;
    // The union runs on the weld grid (a triangle flat there, a sliver a cell wide, adds nothing),
    // with each edge split at the vertices lying on it (T-junctions, within weld_m / 2, as
    // SplitAndRotate finds them): neighbours then share their edges exactly.
    const int64_t grid_area = GridCross(welder.cell(v[0]), welder.cell(v[1]), welder.cell(v[2]));
    if (grid_area == 0) continue;
    std::array<int, 3> ccw = v;
    if (grid_area < 0) std::swap(ccw[1], ccw[2]);
    GridPolygon triangle;
    GridPolygon::ring_type& ring = triangle.outer();
    for (int k = 0; k < 3; ++k) {
      const int a = ccw[static_cast<size_t>(k)], b = ccw[static_cast<size_t>((k + 1) % 3)];
      ring.push_back(welder.cell(a));
      VerticesOnEdge(verts, verts[static_cast<size_t>(a)], a, verts[static_cast<size_t>(b)], b,
                     weld_m, on_edge);
      for (const auto& [s, w] : on_edge) ring.push_back(welder.cell(w));
    }
    ring.push_back(ring.front());  // closed, as GridPolygon is declared
    pieces.push_back(GridMultiPolygon{std::move(triangle)});
  }
  if (pieces.empty()) return absl::InvalidArgumentError("no non-degenerate triangle");
  GridMultiPolygon merged;
  try {
    merged = CascadedUnion(std::move(pieces));
  } catch (const bg::exception& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("the floor triangles' union failed: ", e.what()));
  }
  // Of disconnected pieces the largest; on a tie the one whose first edge comes first.
  std::vector<Loop> loops;
  loops.reserve(merged.size());
  for (const GridPolygon& piece : merged) {
    if (piece.outer().size() < 4) continue;
    loops.push_back(SplitAndRotate(piece.outer(), welder, weld_m));
  }
  std::sort(loops.begin(), loops.end(),
            [](const Loop& a, const Loop& b) { return a.first_key < b.first_key; });
  std::vector<Vec2> best;
  double best_area = 0;
  for (Loop& loop : loops) {
    const double area = Polygon(loop.points).SignedArea();
    if (area > best_area) {
      best_area = area;
      best = std::move(loop.points);
    }
  }
  if (best.empty()) {
    return absl::InvalidArgumentError("the floor triangles have no closed outer boundary");
  }
  // Drop collinear vertices (and spikes) until none is left.
  bool changed = true;
  while (changed && best.size() > 3) {
    changed = false;
    for (size_t i = 0; i < best.size() && best.size() > 3; ++i) {
      const Vec2 prev = best[(i + best.size() - 1) % best.size()];
      const Vec2 next = best[(i + 1) % best.size()];
      const Vec2 a = best[i] - prev, b = next - best[i];
      const double la = Length(a), lb = Length(b);
      if (la < weld_m || lb < weld_m || std::abs(Cross(a, b)) <= 1e-4 * la * lb) {
        best.erase(best.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        --i;
      }
    }
  }
  Polygon polygon = Polygon(std::move(best)).CounterClockwise();
  if (absl::Status s = polygon.Validate(); !s.ok()) return s;
  return polygon;
}

}  // namespace hl::geometry
