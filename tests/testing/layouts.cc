#include "tests/testing/layouts.h"

#include <cstring>

#include "core/base/random.h"

namespace hl::testing {

geometry::Obb LaidOutFootprint(const scene::Room& room, const scene::RoomLayout& layout, size_t i) {
  return scene::Footprint(layout.objects[i].local_bbox, room.objects[i].scale,
                          layout.objects[i].transform);
}

uint64_t HashLayout(const scene::RoomLayout& layout) {
  uint64_t h = base::HashString(layout.room_id);
  auto mix = [&](double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = base::HashCombine(h, bits);
  };
  for (const scene::ObjectLayout& o : layout.objects) {
    h = base::HashCombine(h, base::HashString(o.object_id));
    mix(o.transform.x);
    mix(o.transform.y);
    mix(o.transform.z);
    mix(o.transform.theta);
    h = base::HashCombine(h, (o.placed ? 1u : 0u) + 2u * static_cast<uint64_t>(o.group_id + 1));
    h = base::HashCombine(h, base::HashString(o.parent_id));
  }
  h = base::HashCombine(h, static_cast<uint64_t>(layout.stats.poses_tried));
  return h;
}

}  // namespace hl::testing
