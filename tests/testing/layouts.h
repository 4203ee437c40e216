// What the tests read off a layout the engine returned.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/scene/scene.h"

namespace hl::testing {

// World footprint of layout object `i` of `room`: the box the engine laid out, with the room
// object's scale and the layout's transform. [m]
geometry::Obb LaidOutFootprint(const scene::Room& room, const scene::RoomLayout& layout, size_t i);
// Hash of every transform (to the bit) and flag of `layout`, and of its pose count: equal hashes
// mean the same layout.
uint64_t HashLayout(const scene::RoomLayout& layout);

}  // namespace hl::testing
