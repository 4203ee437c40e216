#include "core/layout/openings.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hl::layout {

using geometry::Vec2;

int NearestWall(const geometry::Polygon& polygon, Vec2 p) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < polygon.size(); ++i) {
    const double d = geometry::DistanceToSegment(p, polygon.EdgeStart(i), polygon.EdgeEnd(i));
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

OpeningBlock MakeOpeningBlock(const scene::Room& room, int index, double depth) {
  const scene::Opening& o = room.openings[index];
  OpeningBlock block;
  block.opening = index;
  block.kind = o.kind;
  block.bottom = o.box.min.y;
  block.top = o.box.max.y;
  const Vec2 center{(o.box.min.x + o.box.max.x) / 2, (o.box.min.z + o.box.max.z) / 2};
  block.wall = NearestWall(room.shape, center);
  const Vec2 a = room.shape.EdgeStart(block.wall);
  const Vec2 b = room.shape.EdgeEnd(block.wall);
  const double len = geometry::Length(b - a);
  const Vec2 d = (b - a) * (1.0 / len);
  const Vec2 n = room.shape.InwardNormal(block.wall);
  // The opening's box projected on the wall direction gives its width.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : {o.box.min.x, o.box.max.x}) {
    for (double z : {o.box.min.z, o.box.max.z}) {
      const double t = geometry::Dot(Vec2{x, z} - a, d);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  block.along_lo = lo;
  block.along_hi = hi;
  block.width = hi - lo;
  const double deep = depth < 0 ? block.width : depth;
  const double mid = (lo + hi) / 2;
  block.box.center = a + d * mid + n * (deep / 2);
  block.box.half = {block.width / 2, deep / 2};
  // Local x along the wall: Rotate({1, 0}, theta) = (cos, -sin) = d.
  block.box.theta = std::atan2(-d.z, d.x);
  return block;
}

std::vector<OpeningBlock> MakeOpeningBlocks(const scene::Room& room, double door_clearance,
                                            double window_clearance) {
  std::vector<OpeningBlock> blocks;
  blocks.reserve(room.openings.size());
  for (size_t i = 0; i < room.openings.size(); ++i) {
    const bool door = room.openings[i].kind == scene::OpeningKind::kDoor;
    blocks.push_back(
        MakeOpeningBlock(room, static_cast<int>(i), door ? door_clearance : window_clearance));
  }
  return blocks;
}

}  // namespace hl::layout
