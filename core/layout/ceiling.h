// Ceiling objects (pendants, chandeliers, ceiling fans): they take no floor space, so the arranger
// never sees them; this places them once the floor is laid out. An object given at a height and
// inside the room keeps its pose. One given at floor level (a model list without poses) hangs with
// its top at the ceiling, at the first spot of: the room's centre, then above each placed group
// (largest first), then a 0.25 m grid of the room's bounds nearest the centre, where its footprint
// lies inside the room and it clears the other ceiling objects and every floor object tall enough
// to reach it. No spot: not placed.
#ifndef HYPERLAYOUT_CORE_LAYOUT_CEILING_H_
#define HYPERLAYOUT_CORE_LAYOUT_CEILING_H_

#include <optional>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/scene/scene.h"

namespace hl::layout {

struct CeilingObject {
  const scene::Aabb3* bbox = nullptr;  // model space
  scene::Vec3 scale{1, 1, 1};
  scene::Transform given;  // the input pose
};

// Something already standing in the room: footprint and vertical extent [m].
struct PlacedExtent {
  geometry::Obb footprint;
  double bottom = 0;
  double top = 0;
};

// Poses of `objects` in order (nullopt: no spot). `anchors` are the placed groups' centres, most
// important first. Deterministic: no random draws.
std::vector<std::optional<scene::Transform>> PlaceCeilingObjects(
    const scene::Room& room, const std::vector<CeilingObject>& objects,
    const std::vector<PlacedExtent>& standing, const std::vector<geometry::Vec2>& anchors);

}  // namespace hl::layout

#endif  // HYPERLAYOUT_CORE_LAYOUT_CEILING_H_
