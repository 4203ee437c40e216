// Random floors for the outline tests and benchmarks: a polyomino of grid cells without holes and
// without cells that touch only at a corner, triangulated the way 3D-FRONT's Floor meshes are
// (two triangles per cell or per 2 x 1 rectangle, T-junctions where a rectangle's long side meets
// two cells, triangles in random vertex order and orientation), with its expected outline.
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"

namespace hl::geometry_test {

using geometry::Rotate;
using geometry::Vec2;

struct GridFloor {
  std::vector<std::array<Vec2, 3>> triangles;
  // The union's outline: counter-clockwise, no collinear vertex, starting at its lowest-x then
  // lowest-z corner.
  std::vector<Vec2> outline;
};

// Rotates `loop` to start at its lexicographically smallest (x, then z) vertex.
inline std::vector<Vec2> StartAtSmallest(std::vector<Vec2> loop) {
  auto smallest = std::min_element(loop.begin(), loop.end(), [](Vec2 a, Vec2 b) {
    return a.x < b.x || (a.x == b.x && a.z < b.z);
  });
  std::rotate(loop.begin(), smallest, loop.end());
  return loop;
}

namespace grid_internal {

using Cell = std::pair<int, int>;

// The cells' boundary as directed unit edges, start -> end, counter-clockwise around the cells;
// empty when a corner has two outgoing edges (cells touching only at a corner).
inline std::map<Cell, Cell> BoundaryEdges(const std::set<Cell>& cells) {
  std::map<Cell, Cell> next;
  auto add = [&](Cell a, Cell b) { return next.emplace(a, b).second; };
  for (const auto& [i, j] : cells) {
    const bool ok = (cells.count({i, j - 1}) || add({i, j}, {i + 1, j})) &&
                    (cells.count({i + 1, j}) || add({i + 1, j}, {i + 1, j + 1})) &&
                    (cells.count({i, j + 1}) || add({i + 1, j + 1}, {i, j + 1})) &&
                    (cells.count({i - 1, j}) || add({i, j + 1}, {i, j}));
    if (!ok) return {};
  }
  return next;
}

// The corners of the single boundary loop from its smallest corner, collinear ones dropped;
// empty when the boundary is more than one loop (a hole) or has a pinch.
inline std::vector<Cell> OuterCorners(const std::set<Cell>& cells) {
  const std::map<Cell, Cell> next = BoundaryEdges(cells);
  if (next.empty()) return {};
  std::vector<Cell> loop;
  Cell v = next.begin()->first;
  do {
    loop.push_back(v);
    v = next.at(v);
  } while (v != loop.front() && loop.size() <= next.size());
  if (loop.size() != next.size()) return {};
  std::vector<Cell> corners;
  for (size_t k = 0; k < loop.size(); ++k) {
    const Cell a = loop[(k + loop.size() - 1) % loop.size()], b = loop[k];
    const Cell c = loop[(k + 1) % loop.size()];
    const long cross = long(b.first - a.first) * (c.second - b.second) -
                       long(b.second - a.second) * (c.first - b.first);
    if (cross != 0) corners.push_back(b);
  }
  return corners;
}

}  // namespace grid_internal

// A floor of `cells` cells of `cell_m` [m] from `origin`, turned by `theta` [rad] about `origin`.
inline GridFloor RandomGridFloor(std::mt19937& rng, int cells, double cell_m = 0.5,
                                 Vec2 origin = {}, double theta = 0) {
  using grid_internal::Cell;
  std::set<Cell> set = {{0, 0}};
  std::vector<Cell> order = {{0, 0}};
  const Cell steps[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (static_cast<int>(set.size()) < cells) {
    const Cell from = order[std::uniform_int_distribution<size_t>(0, order.size() - 1)(rng)];
    const Cell step = steps[std::uniform_int_distribution<int>(0, 3)(rng)];
    const Cell c{from.first + step.first, from.second + step.second};
    if (set.count(c)) continue;
    set.insert(c);
    if (grid_internal::OuterCorners(set).empty()) {
      set.erase(c);
      continue;
    }
    order.push_back(c);
  }
  const double cos_t = std::cos(theta), sin_t = std::sin(theta);
  auto point = [&](int i, int j) {
    return origin + Rotate(Vec2{i * cell_m, j * cell_m}, cos_t, sin_t);
  };
  GridFloor floor;
  std::bernoulli_distribution merge(0.3), coin(0.5);
  std::set<Cell> done;
  auto rectangle = [&](int i0, int j0, int i1, int j1) {
    std::array<Vec2, 4> q = {point(i0, j0), point(i1, j0), point(i1, j1), point(i0, j1)};
    if (coin(rng)) std::rotate(q.begin(), q.begin() + 1, q.end());  // the other diagonal
    for (std::array<Vec2, 3> t :
         {std::array<Vec2, 3>{q[0], q[1], q[2]}, std::array<Vec2, 3>{q[0], q[2], q[3]}}) {
      std::rotate(t.begin(), t.begin() + std::uniform_int_distribution<int>(0, 2)(rng), t.end());
      if (coin(rng)) std::swap(t[1], t[2]);  // clockwise
      floor.triangles.push_back(t);
    }
  };
  for (const Cell& c : order) {  // growth order: neighbours are listed close together
    if (done.count(c)) continue;
    const Cell right{c.first + 1, c.second};
    if (set.count(right) && !done.count(right) && merge(rng)) {
      rectangle(c.first, c.second, c.first + 2, c.second + 1);
      done.insert(right);
    } else {
      rectangle(c.first, c.second, c.first + 1, c.second + 1);
    }
    done.insert(c);
  }
  for (const Cell& c : grid_internal::OuterCorners(set)) {
    floor.outline.push_back(point(c.first, c.second));
  }
  floor.outline = StartAtSmallest(std::move(floor.outline));
  return floor;
}

}  // namespace hl::geometry_test
