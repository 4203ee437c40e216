#include "core/scene/tiers.h"

#include <algorithm>
#include <array>
#include <map>

namespace hl::scene {

std::optional<Tier> ObservedTier(const Room& room, const std::vector<std::optional<Aabb3>>& boxes,
                                 size_t object) {
  if (object >= boxes.size() || !boxes[object]) return std::nullopt;
  const Object& o = room.objects[object];
  const Aabb3& b = *boxes[object];
  const double bottom = o.transform.y + b.min.y * o.scale.y;
  const double top = o.transform.y + b.max.y * o.scale.y;
  const Obb footprint = Footprint(b, o.scale, o.transform);
  if (bottom < 0.03) return top - bottom < 0.03 ? Tier::kRug : Tier::kFloor;
  // Resting on another object's top, its centre over that object.
  for (size_t k = 0; k < room.objects.size(); ++k) {
    if (k == object || !boxes[k]) continue;
    const Object& s = room.objects[k];
    const double s_top = s.transform.y + boxes[k]->max.y * s.scale.y;
    if (std::abs(s_top - bottom) > 0.03) continue;
    if (geometry::Contains(Footprint(*boxes[k], s.scale, s.transform), footprint.center)) {
      return Tier::kSurface;
    }
  }
  if (bottom >= 1.5 && top >= room.height - 0.3) return Tier::kCeiling;
  if (bottom >= 0.3) {
    double wall = 1e300;
    for (const Vec2& c : footprint.Corners()) {
      for (size_t e = 0; e < room.shape.size(); ++e) {
        wall = std::min(
            wall, geometry::DistanceToSegment(c, room.shape.EdgeStart(e), room.shape.EdgeEnd(e)));
      }
    }
    if (wall <= 0.15) return Tier::kWall;
    if (bottom >= 1.5) return Tier::kCeiling;
    return Tier::kSurface;  // on something the data does not show, or held in the air
  }
  return Tier::kFloor;
}

std::vector<std::pair<std::string, Tier>> TiersFromRooms(const std::vector<const Room*>& rooms,
                                                         const ModelCatalog& catalog) {
  std::map<std::string, std::array<int, 5>> votes;
  std::vector<std::optional<Aabb3>> boxes;
  for (const Room* room : rooms) {
    boxes.assign(room->objects.size(), std::nullopt);
    for (size_t i = 0; i < room->objects.size(); ++i) {
      const Object& o = room->objects[i];
      if (const Model* m = catalog.Find(o.model_id)) {
        boxes[i] = m->bbox;
      } else {
        boxes[i] = o.local_bbox;
      }
    }
    for (size_t i = 0; i < room->objects.size(); ++i) {
      if (const std::optional<Tier> t = ObservedTier(*room, boxes, i)) {
        auto [it, inserted] = votes.try_emplace(room->objects[i].model_id);
        if (inserted) it->second.fill(0);
        ++it->second[static_cast<int>(*t)];
      }
    }
  }
  std::vector<std::pair<std::string, Tier>> out;
  out.reserve(votes.size());
  for (const auto& [model, count] : votes) {
    int best = 0;
    for (int t = 1; t < 5; ++t) {
      if (count[t] > count[best]) best = t;
    }
    out.push_back({model, static_cast<Tier>(best)});
  }
  return out;
}

}  // namespace hl::scene
