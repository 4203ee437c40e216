// Footprints of secondaries placed at their relative poses, in the dominant's (normalised) frame,
// used by pattern chains and hyper-relations to test collisions between priors.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/geometry/geometry.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors::internal {

struct PriorFootprint {
  geometry::Obb box;
  double radius = 0;  // circumscribed circle around box.center [m]
  double inner = 0;   // inscribed circle [m]
};

// The model's AABB at scale 1 placed at `pose` (design 3.3: footprints from the secondary's bbox).
inline PriorFootprint FootprintAt(const scene::Model& model, const RelativePose& pose) {
  PriorFootprint f;
  f.box = scene::Footprint(model.bbox, scene::Vec3{1, 1, 1}, pose);
  f.radius = std::hypot(f.box.half.x, f.box.half.z);
  f.inner = std::min(f.box.half.x, f.box.half.z);
  return f;
}

// True when the footprints overlap with clearance `gap` >= 0 [m] (geometry::Overlaps). The
// circumscribed circles reject far pairs and the inscribed ones accept near-duplicates (the bulk
// of a prior set) before the separating-axis test.
inline bool Collide(const PriorFootprint& a, const PriorFootprint& b, double gap) {
  const double reach = a.radius + b.radius + 2 * gap;
  const geometry::Vec2 d = a.box.center - b.box.center;
  const double d2 = geometry::Dot(d, d);
  if (d2 >= reach * reach) return false;
  const double core = a.inner + b.inner;
  if (d2 < core * core) return true;
  return geometry::Overlaps(a.box, b.box, gap);
}

}  // namespace hl::priors::internal
