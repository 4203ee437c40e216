#include "core/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "core/layout/openings.h"

namespace hl::eval {
namespace {

using geometry::Obb;
using geometry::Vec2;

struct Item {
  Obb box;
  double bottom = 0, top = 0;
  scene::Tier tier = scene::Tier::kFloor;
  bool seat = false;     // chair, stool, seat: may tuck under a table or desk
  bool support = false;  // table or desk
  int group = -1;
  int index = -1;
};

bool HasWord(absl::string_view category, absl::string_view word) {
  return absl::StrContains(absl::AsciiStrToLower(category), word);
}

// Largest 4-connected component of free cells and whether each door block touches it.
struct Walkability {
  double ratio = 1;
  std::vector<bool> door_reached;
};

Walkability Walk(const scene::Room& room, const std::vector<Item>& items,
                 const std::vector<layout::OpeningBlock>& doors, const EvalOptions& o) {
  Walkability result;
  result.door_reached.assign(doors.size(), false);
  const geometry::Aabb2 b = room.shape.Bounds();
  const double cell = o.raster_m;
  const int nx = std::max(1, static_cast<int>(std::ceil(b.Width() / cell)));
  const int nz = std::max(1, static_cast<int>(std::ceil(b.Depth() / cell)));
  std::vector<Obb> grown;
  for (const Item& it : items) {
    if (it.tier != scene::Tier::kFloor) continue;
    Obb g = it.box;
    g.half.x += o.grow_m;
    g.half.z += o.grow_m;
    grown.push_back(g);
  }
  std::vector<geometry::Aabb2> grown_bounds;
  grown_bounds.reserve(grown.size());
  for (const Obb& g : grown) grown_bounds.push_back(g.Bounds());
  // 0 outside or occupied, 1 free, then component labels >= 2.
  std::vector<int32_t> label(static_cast<size_t>(nx) * nz, 0);
  int64_t free_cells = 0;
  for (int j = 0; j < nz; ++j) {
    for (int i = 0; i < nx; ++i) {
      const Vec2 p{b.min.x + (i + 0.5) * cell, b.min.z + (j + 0.5) * cell};
      if (!geometry::Contains(room.shape, p)) continue;
      bool occupied = false;
      for (size_t k = 0; k < grown.size() && !occupied; ++k) {
        const auto& gb = grown_bounds[k];
        if (p.x < gb.min.x || p.x > gb.max.x || p.z < gb.min.z || p.z > gb.max.z) continue;
        occupied = geometry::Contains(grown[k], p);
      }
      if (!occupied) {
        label[static_cast<size_t>(j) * nx + i] = 1;
        ++free_cells;
      }
    }
  }
  if (free_cells == 0) {
    result.ratio = 0;
    return result;
  }
  int32_t next = 2, best_label = -1;
  int64_t best_size = 0;
  std::vector<int32_t> stack;
  for (size_t start = 0; start < label.size(); ++start) {
    if (label[start] != 1) continue;
    int64_t size = 0;
    stack.assign(1, static_cast<int32_t>(start));
    label[start] = next;
    while (!stack.empty()) {
      const int32_t c = stack.back();
      stack.pop_back();
      ++size;
      const int i = c % nx, j = c / nx;
      const int32_t nb[4] = {i > 0 ? c - 1 : -1, i + 1 < nx ? c + 1 : -1, j > 0 ? c - nx : -1,
                             j + 1 < nz ? c + nx : -1};
      for (int32_t d : nb) {
        if (d >= 0 && label[d] == 1) {
          label[d] = next;
          stack.push_back(d);
        }
      }
    }
    if (size > best_size) {
      best_size = size;
      best_label = next;
    }
    ++next;
  }
  result.ratio = static_cast<double>(best_size) / static_cast<double>(free_cells);
  for (size_t d = 0; d < doors.size(); ++d) {
    const geometry::Aabb2 db = doors[d].box.Bounds();
    const int i0 = std::max(0, static_cast<int>(std::floor((db.min.x - b.min.x) / cell)));
    const int i1 = std::min(nx - 1, static_cast<int>(std::floor((db.max.x - b.min.x) / cell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((db.min.z - b.min.z) / cell)));
    const int j1 = std::min(nz - 1, static_cast<int>(std::floor((db.max.z - b.min.z) / cell)));
    for (int j = j0; j <= j1 && !result.door_reached[d]; ++j) {
      for (int i = i0; i <= i1; ++i) {
        if (label[static_cast<size_t>(j) * nx + i] != best_label) continue;
        const Vec2 p{b.min.x + (i + 0.5) * cell, b.min.z + (j + 0.5) * cell};
        if (geometry::Contains(doors[d].box, p)) {
          result.door_reached[d] = true;
          break;
        }
      }
    }
  }
  return result;
}

}  // namespace

RoomMetrics EvaluateRoom(const scene::Room& room, const scene::RoomLayout& layout,
                         const scene::ModelCatalog* catalog, const EvalOptions& o) {
  RoomMetrics m;
  m.room_id = room.id;
  std::vector<Item> items;
  std::vector<int> parent_index(room.objects.size(), -1);
  const size_t n = std::min(room.objects.size(), layout.objects.size());
  for (size_t i = 0; i < n; ++i) {
    const scene::Object& obj = room.objects[i];
    const scene::ObjectLayout& ol = layout.objects[i];
    // The catalog's category and tier; else the input's own category and the same tier table the
    // catalog readers use (so inputs that carry their boxes and categories score the same with and
    // without --models); else an object above 5 cm stands on a surface.
    const scene::Model* model = catalog != nullptr ? catalog->Find(obj.model_id) : nullptr;
    const std::string& category = model != nullptr ? model->category : obj.category;
    scene::Tier tier = model != nullptr ? model->tier
                       : !category.empty()
                           ? scene::DefaultTierForCategory(category)
                           : (ol.transform.y > 0.05 ? scene::Tier::kSurface : scene::Tier::kFloor);
    if (tier == scene::Tier::kCeiling) continue;
    ++m.furniture;
    if (!ol.placed) continue;
    ++m.placed;
    Item it;
    it.box = scene::Footprint(ol.local_bbox, obj.scale, ol.transform);
    it.bottom = ol.transform.y + ol.local_bbox.min.y * obj.scale.y;
    it.top = ol.transform.y + ol.local_bbox.max.y * obj.scale.y;
    it.tier = tier;
    it.seat = HasWord(category, "chair") || HasWord(category, "stool") || HasWord(category, "seat");
    it.support = HasWord(category, "table") || HasWord(category, "desk");
    it.group = ol.group_id;
    it.index = static_cast<int>(i);
    if (!ol.parent_id.empty()) {
      for (size_t k = 0; k < room.objects.size(); ++k) {
        if (room.objects[k].id == ol.parent_id) parent_index[i] = static_cast<int>(k);
      }
    }
    items.push_back(it);
  }
  // Out of bounds.
  for (const Item& it : items) {
    Obb inner = it.box;
    inner.half.x = std::max(0.0, inner.half.x - o.oob_tolerance_m);
    inner.half.z = std::max(0.0, inner.half.z - o.oob_tolerance_m);
    if (geometry::AreaOutside(room.shape, inner) > o.oob_area_m2) ++m.oob;
  }
  // Collisions within a tier.
  std::vector<bool> colliding(items.size(), false);
  for (size_t a = 0; a < items.size(); ++a) {
    for (size_t b = a + 1; b < items.size(); ++b) {
      const Item& x = items[a];
      const Item& y = items[b];
      if (x.tier != y.tier || x.tier == scene::Tier::kWall) continue;
      if (std::min(x.top, y.top) - std::max(x.bottom, y.bottom) <= o.collision_height_m) continue;
      if (!geometry::Overlaps(x.box.Bounds(), y.box.Bounds())) continue;
      if (geometry::OverlapArea(x.box, y.box) <= o.collision_area_m2) continue;
      if ((x.seat && y.support) || (y.seat && x.support)) continue;  // tucked under
      colliding[a] = colliding[b] = true;
      if (x.group < 0 || x.group != y.group) {
        ++m.col_between_groups;
      } else if (parent_index[x.index] == y.index || parent_index[y.index] == x.index) {
        ++m.col_parent_child;
      } else {
        ++m.col_siblings;
      }
    }
  }
  m.col_objects = static_cast<int>(std::count(colliding.begin(), colliding.end(), true));
  // Doors and windows.
  std::vector<layout::OpeningBlock> doors;
  for (size_t k = 0; k < room.openings.size(); ++k) {
    if (room.openings[k].kind == scene::OpeningKind::kDoor) {
      doors.push_back(layout::MakeOpeningBlock(room, static_cast<int>(k), o.door_clearance_m));
    }
  }
  m.doors = static_cast<int>(doors.size());
  for (const auto& d : doors) {
    bool blocked = false;
    for (const Item& it : items) {
      if (it.tier == scene::Tier::kFloor &&
          geometry::OverlapArea(it.box, d.box) > o.collision_area_m2) {
        blocked = true;
      }
    }
    m.doors_blocked += blocked ? 1 : 0;
  }
  std::vector<bool> blocks_window(items.size(), false);
  for (size_t k = 0; k < room.openings.size(); ++k) {
    if (room.openings[k].kind != scene::OpeningKind::kWindow) continue;
    const auto w = layout::MakeOpeningBlock(room, static_cast<int>(k), o.window_reach_m);
    const double mid = (w.bottom + w.top) / 2;
    for (size_t i = 0; i < items.size(); ++i) {
      const Item& it = items[i];
      if (it.tier != scene::Tier::kFloor || it.top <= mid) continue;
      if (geometry::OverlapArea(it.box, w.box) > o.collision_area_m2) blocks_window[i] = true;
    }
  }
  m.win_block = static_cast<int>(std::count(blocks_window.begin(), blocks_window.end(), true));
  const Walkability walk = Walk(room, items, doors, o);
  m.walkable = walk.ratio;
  m.doors_reached =
      static_cast<int>(std::count(walk.door_reached.begin(), walk.door_reached.end(), true));
  return m;
}

TotalMetrics Summarize(absl::Span<const RoomMetrics> rooms) {
  TotalMetrics t;
  int oob = 0, col = 0, scene_any = 0, scene_between = 0, scene_sib = 0, scene_pc = 0, blocked = 0,
      win = 0, doors = 0, reached = 0;
  double walkable = 0;
  for (const RoomMetrics& r : rooms) {
    ++t.rooms;
    t.furniture += r.furniture;
    t.placed_objects += r.placed;
    oob += r.oob;
    col += r.col_objects;
    scene_any += r.col_objects > 0 ? 1 : 0;
    scene_between += r.col_between_groups > 0 ? 1 : 0;
    scene_sib += r.col_siblings > 0 ? 1 : 0;
    scene_pc += r.col_parent_child > 0 ? 1 : 0;
    t.sibling_collisions += r.col_siblings;
    blocked += r.doors_blocked > 0 ? 1 : 0;
    win += r.win_block;
    doors += r.doors;
    reached += r.doors_reached;
    walkable += r.walkable;
  }
  auto share = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  t.placed = share(t.placed_objects, t.furniture);
  t.oob = share(oob, t.placed_objects);
  t.col_obj = share(col, t.placed_objects);
  t.col_scene = share(scene_any, t.rooms);
  t.col_scene_between_groups = share(scene_between, t.rooms);
  t.col_scene_siblings = share(scene_sib, t.rooms);
  t.col_scene_parent_child = share(scene_pc, t.rooms);
  t.door_block = share(blocked, t.rooms);
  t.win_block = share(win, t.placed_objects);
  t.walkable = share(walkable, t.rooms);
  t.door_reach = doors > 0 ? share(reached, doors) : 1.0;
  return t;
}

}  // namespace hl::eval
