// Doors and windows as blocks on the floor plane (design 3.8): the opening's extent along its wall,
// pushed into the room by a clearance. Shared by the arranger, the metrics (core/eval) and
// previews.
#pragma once

#include <vector>

#include "core/geometry/geometry.h"
#include "core/scene/scene.h"

namespace hl::layout {

// An opening's clearance block. Immutable value.
struct OpeningBlock {
  int opening = -1;  // index into Room::openings
  scene::OpeningKind kind = scene::OpeningKind::kDoor;
  int wall = -1;               // index of the nearest polygon edge
  geometry::Obb box;           // from the wall line `depth` metres into the room, opening's width
  double width = 0;            // opening's extent along the wall [m]
  double bottom = 0, top = 0;  // opening's vertical extent [m]
  double along_lo = 0, along_hi = 0;  // opening's extent along its wall, from the wall's start [m]
};

// Index of the room edge nearest to point `p`.
int NearestWall(const geometry::Polygon& polygon, geometry::Vec2 p);

// The block of `room.openings[index]`: `depth` < 0 means "as deep as the opening is wide"
// (the door clearance default). The block starts at the wall line.
OpeningBlock MakeOpeningBlock(const scene::Room& room, int index, double depth);

// Blocks of every opening: doors with `door_clearance` (< 0: the door's width), windows with
// `window_clearance`. [m]
std::vector<OpeningBlock> MakeOpeningBlocks(const scene::Room& room, double door_clearance,
                                            double window_clearance);

}  // namespace hl::layout
