// Layout quality metrics (design 7): what `hyperlayout eval` prints and the tests assert.
#pragma once

#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/scene/scene.h"

namespace hl::eval {

struct EvalOptions {
  double oob_area_m2 = 1e-3;         // area outside the room that counts as out of bounds [m^2]
  double oob_tolerance_m = 0.02;     // footprints shrink by this before the oob test [m]
  double collision_area_m2 = 1e-3;   // footprint overlap that counts as a collision [m^2]
  double collision_height_m = 0.02;  // vertical overlap needed as well [m]
  double door_clearance_m = -1;      // <0: as deep as the door is wide [m]
  double window_reach_m = 0.5;       // tall objects this close to a window block it [m]
  double raster_m = 0.02;            // walkable-area raster cell [m]
  double grow_m = 0.15;              // footprints grow by this for the walkable area [m]
};

// Metrics of one room. Counts are over the room's furniture (every object except ceiling-tier).
struct RoomMetrics {
  std::string room_id;
  int furniture = 0;
  int placed = 0;
  int oob = 0;                 // placed objects leaving the room
  int col_objects = 0;         // placed objects in at least one collision
  int col_between_groups = 0;  // colliding pairs by kind
  int col_siblings = 0;
  int col_parent_child = 0;
  int doors = 0;
  int doors_blocked = 0;  // doors whose clearance a floor object enters
  int doors_reached = 0;  // doors whose clearance touches the largest walkable region
  int win_block = 0;      // objects above a window's mid-height within window_reach_m of it
  double walkable = 1;    // largest connected free area / free area (PhyScene R_walkable)
};

// Shares over a set of rooms (design 7). Object shares are over placed furniture, room shares over
// rooms; `walkable` is the mean over rooms.
struct TotalMetrics {
  int rooms = 0;
  int furniture = 0;
  int placed_objects = 0;
  double placed = 0;
  double oob = 0;
  double col_obj = 0;
  double col_scene = 0;
  double col_scene_between_groups = 0;
  double col_scene_siblings = 0;
  double col_scene_parent_child = 0;
  int sibling_collisions = 0;  // colliding sibling pairs, summed
  double door_block = 0;
  double win_block = 0;
  double walkable = 0;
  double door_reach = 0;
};

// `layout.objects[i]` belongs to `room.objects[i]`. `catalog` (may be null) gives tiers and
// categories (a seat tucked under its table or desk is no collision); for a model it does not
// know, the input object's own category (scene::Object::category) with the catalog readers' tier
// table; without either, an object above 5 cm is taken as standing on a surface. Pure,
// thread-safe.
RoomMetrics EvaluateRoom(const scene::Room& room, const scene::RoomLayout& layout,
                         const scene::ModelCatalog* catalog, const EvalOptions& options = {});

TotalMetrics Summarize(absl::Span<const RoomMetrics> rooms);

}  // namespace hl::eval
