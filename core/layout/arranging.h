// Geometric arranging (design 3.8, the paper's Algorithm 1): coherent groups, each the union of its
// members' oriented footprints, are placed along the room's walls from the free spans of each wall;
// doors and windows are blocks. A group that finds no pose is re-sampled, then sheds secondaries.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "core/layout/engine.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::layout {

// One member's footprint in the group frame, with its top (windows only block what rises above
// their mid-height).
struct MemberBox {
  geometry::Obb box;
  double top = 0;  // [m] above the floor
};

// A coherent group as the arranger sees it, in the group frame (root at the origin facing +Z, the
// group's back towards -Z).
struct GroupShape {
  // The floor members and the objects standing on them (rugs, wall- and ceiling-tier objects
  // apart): their union is what must stay clear of other groups, doors and (by height) windows.
  std::vector<MemberBox> boxes;
  // Rug members: inside the room and clear of other groups' rugs, nothing else.
  std::vector<geometry::Obb> rugs;
  double height = 0;  // top of the tallest member [m]
  double area = 0;    // area of the union of `boxes` (of `rugs` for a rug-only group) [m^2]
  // Rotation of the group frame against its wall when `wall` has no samples: a multiple of pi/2
  // that puts the side without secondaries against the wall (OpenSideTurn). [rad]
  double turn = 0;
  // Lifting/orientation samples; nullptr or empty: flush, facing in (turned by `turn`).
  const priors::WallPriors* wall = nullptr;
  // A run (counters, wardrobes, shelving: scene::RunFamilyForCategory): the index of the group
  // this one continues, placed just before it; it is first tried beside that group along the same
  // wall, then around the corner onto the next or the previous wall. -1: not in a run.
  int follows = -1;
  bool starts_run = false;  // the first piece of a run: tried in the walls' corners first

  // False for a rug-only group: it only avoids other rugs.
  bool floor_layer() const { return !boxes.empty(); }
};

// Fills `area` from `boxes` (or `rugs`): the sum of the boxes' areas less their pairwise overlaps
// (exact unless three boxes share a point).
void ComputeUnionArea(GroupShape& shape);

// The rotation (0, pi, -pi/2 or pi/2) that turns the side of `root` (the root's footprint in the
// group frame) with the least secondary footprint area beyond it towards the wall; the group's back
// (-Z) is preferred on ties, then +Z, -X, +X. `secondaries` are the floor secondaries' footprints.
double OpenSideTurn(const geometry::Aabb2& root, const std::vector<geometry::Obb>& secondaries);

// A wall-tier object: hung with its back on a wall at height `bottom`.
struct WallObjectShape {
  double width = 0;   // along the wall [m]
  double depth = 0;   // away from the wall [m]
  double bottom = 0;  // [m] above the floor
  double top = 0;     // [m]
  int follows = -1;   // a run of hung cabinets: the wall object this one continues (see GroupShape)
  bool starts_run = false;  // the first of such a run: tried in the walls' corners first
};

// Where a placed group ended up (world frame).
struct PlacedGroup {
  scene::Transform pose;  // group frame -> world (y = 0)
  int wall = -1;          // the wall its back is against
};

struct ArrangeResult {
  // Same order as the input groups, then the groups shed while arranging, in the order shed.
  std::vector<std::optional<PlacedGroup>> groups;
  // Per wall object: its footprint centre (x, z), its bottom (y) and its facing (theta).
  std::vector<std::optional<scene::Transform>> wall_objects;
  int64_t poses_tried = 0;
  int groups_degraded = 0;  // groups that shed at least one secondary
};

// Called when group `group` found no pose: may replace `shape` by another in-group sample and
// return true to have it tried again (at most LayoutOptions::max_resamples times per group).
using Resampler = std::function<bool(int group, GroupShape& shape)>;
// Called when group `group` found no pose after its re-samples: removes its least essential
// secondary from `shape` (leaving the rest's footprint) and returns the removed part as a group of
// its own, which is arranged in its turn by area among the groups not tried yet and gets the next
// index in ArrangeResult::groups; nullopt when nothing is left to shed.
using Shedder = std::function<std::optional<GroupShape>(int group, GroupShape& shape)>;

// Places `groups` (largest footprint first) and then `wall_objects` in `room`. Never fails: a group
// or wall object with no accepted pose is nullopt. Groups shed by `shed` are appended to `groups`.
// Deterministic for a given rng state (and deterministic callbacks).
ArrangeResult ArrangeGroups(const scene::Room& room, std::vector<GroupShape>& groups,
                            const std::vector<WallObjectShape>& wall_objects,
                            const LayoutOptions& options, base::Rng& rng,
                            const Resampler& resample = nullptr, const Shedder& shed = nullptr);

}  // namespace hl::layout
