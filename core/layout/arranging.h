// Geometric arranging (design 3.8, the paper's Algorithm 1): coherent groups, simplified to
// rectangles with a height, are placed along the room's walls; doors and windows are blocks.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "absl/types/span.h"
#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "core/layout/engine.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::layout {

// A coherent group as the arranger sees it, in the group frame (root at the origin facing +Z, the
// group's back towards -Z).
struct GroupShape {
  geometry::Aabb2 footprint;  // AABB of the floor members' footprints: what must not overlap
  geometry::Aabb2 extent;   // AABB of every member on the floor (rugs included): stays in the room
  double height = 0;        // top of the tallest member [m]
  bool floor_layer = true;  // false for a rug-only group: it only avoids other rugs
  bool has_rug = false;     // rug members: their AABB must not overlap other groups' rugs
  geometry::Aabb2 rug;
  const priors::WallPriors* wall =
      nullptr;  // lifting/orientation samples; nullptr: flush, facing in
};

// A wall-tier object: hung with its back on a wall at height `bottom`.
struct WallObjectShape {
  double width = 0;   // along the wall [m]
  double depth = 0;   // away from the wall [m]
  double bottom = 0;  // [m] above the floor
  double top = 0;     // [m]
};

// Where a placed group ended up (world frame).
struct PlacedGroup {
  scene::Transform pose;    // group frame -> world (y = 0)
  geometry::Obb footprint;  // world footprint
  int wall = -1;            // the wall its back is against
};

struct ArrangeResult {
  std::vector<std::optional<PlacedGroup>> groups;  // same order as the input groups
  // Per wall object: its footprint centre (x, z), its bottom (y) and its facing (theta).
  std::vector<std::optional<scene::Transform>> wall_objects;
  int64_t poses_tried = 0;
};

// Called when group `group` found no pose: may replace `shape` by another in-group sample and
// return true to have it tried again (at most LayoutOptions::max_resamples times per group).
using Resampler = std::function<bool(int group, GroupShape& shape)>;

// Places `groups` (largest footprint first) and then `wall_objects` in `room`. Never fails: a group
// or wall object with no accepted pose is nullopt. Deterministic for a given rng state (and a
// deterministic `resample`). `groups` may be changed by `resample`.
ArrangeResult ArrangeGroups(const scene::Room& room, absl::Span<GroupShape> groups,
                            absl::Span<const WallObjectShape> wall_objects,
                            const LayoutOptions& options, base::Rng& rng,
                            const Resampler& resample = nullptr);

}  // namespace hl::layout
