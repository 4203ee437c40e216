#include "core/scene/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/base/map_util.h"

namespace hl::scene {
namespace {

// Lower-cased words of a category: "Coffee_Table" -> {"coffee", "table"}.
std::vector<std::string> CategoryWords(absl::string_view category) {
  std::vector<std::string> words;
  for (absl::string_view w :
       absl::StrSplit(category, absl::ByAnyChar(" _-/,&"), absl::SkipEmpty())) {
    words.push_back(absl::AsciiStrToLower(w));
  }
  return words;
}

bool HasWord(const std::vector<std::string>& words, absl::string_view w) {
  return std::find(words.begin(), words.end(), w) != words.end();
}

bool IsFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Transform Compose(const Transform& parent, const Transform& child) {
  const Vec2 p = geometry::Rotate({child.x, child.z}, parent.theta);
  return {parent.x + p.x, parent.y + child.y, parent.z + p.z,
          geometry::WrapAngle(parent.theta + child.theta)};
}

Transform Relative(const Transform& frame, const Transform& world) {
  const Vec2 p = geometry::Rotate({world.x - frame.x, world.z - frame.z}, -frame.theta);
  return {p.x, world.y - frame.y, p.z, geometry::WrapAngle(world.theta - frame.theta)};
}

absl::string_view TierName(Tier tier) {
  switch (tier) {
    case Tier::kRug:
      return "rug";
    case Tier::kFloor:
      return "floor";
    case Tier::kSurface:
      return "surface";
    case Tier::kWall:
      return "wall";
    case Tier::kCeiling:
      return "ceiling";
  }
  return "floor";
}

std::optional<Tier> ParseTier(absl::string_view name) {
  const std::string n = absl::AsciiStrToLower(name);
  if (n == "rug") return Tier::kRug;
  if (n == "floor") return Tier::kFloor;
  if (n == "surface") return Tier::kSurface;
  if (n == "wall") return Tier::kWall;
  if (n == "ceiling") return Tier::kCeiling;
  return std::nullopt;
}

std::string NormalizeCategory(absl::string_view category) {
  std::string out;
  out.reserve(category.size());
  for (char c : category) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    } else if (!out.empty() && out.back() != '_') {
      out.push_back('_');
    }
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out;
}

absl::string_view RunFamilyForCategory(absl::string_view category) {
  struct Entry {
    const char* name;
    const char* family;
  };
  static constexpr Entry kTable[] = {
      {"kitchen_cabinet", "kitchen_cabinet"},
      {"kitchen_counter", "kitchen_cabinet"},
      {"base_cabinet", "kitchen_cabinet"},
      {"counter", "kitchen_cabinet"},
      {"cabinet", "kitchen_cabinet"},
      {"sink_cabinet", "kitchen_cabinet"},
      {"wardrobe", "wardrobe"},
      {"wardrobe_cabinet", "wardrobe"},
      {"closet", "wardrobe"},
      {"children_cabinet", "wardrobe"},
      {"shelving", "shelving"},
      {"shelf", "shelving"},
      {"bookshelf", "shelving"},
      {"bookcase", "shelving"},
      {"bookcase_jewelry_armoire", "shelving"},
      {"shoes_cabinet", "shelving"},
      {"hanging_kitchen_cabinet", "hanging_cabinet"},
      {"wall_cabinet", "hanging_cabinet"},
  };
  const std::string name = NormalizeCategory(category);
  for (const Entry& e : kTable) {
    if (name == e.name) return e.family;
  }
  return "";
}

Tier DefaultTierForCategory(absl::string_view category) {
  // Whole normalized names only: a category absent here is floor furniture. Names from the
  // default corpus, 3D-FUTURE (model_info categories and super-categories) and the reference
  // system's catalog. `tv_stand` is floor furniture; 3D-FRONT's `Lighting` hangs from the ceiling.
  struct Entry {
    const char* name;
    Tier tier;
  };
  static constexpr Entry kTable[] = {
      {"rug", Tier::kRug},
      {"carpet", Tier::kRug},
      {"mat", Tier::kRug},
      {"floor_mat", Tier::kRug},
      {"doormat", Tier::kRug},
      {"lighting", Tier::kCeiling},
      {"pendant_lamp", Tier::kCeiling},
      {"ceiling_lamp", Tier::kCeiling},
      {"ceiling_light", Tier::kCeiling},
      {"chandelier", Tier::kCeiling},
      {"ceiling_fan", Tier::kCeiling},
      {"picture", Tier::kWall},
      {"painting", Tier::kWall},
      {"wall_picture", Tier::kWall},
      {"wall_painting", Tier::kWall},
      {"wall_mirror", Tier::kWall},
      {"wall_art", Tier::kWall},
      {"wall_decoration", Tier::kWall},
      {"wall_lamp", Tier::kWall},
      {"mirror", Tier::kWall},
      {"clock", Tier::kWall},
      {"wall_clock", Tier::kWall},
      {"curtain", Tier::kWall},
      {"air_conditioner", Tier::kWall},
      {"range_hood", Tier::kWall},
      {"range_hood_with_cabinet", Tier::kWall},
      {"hanging_kitchen_cabinet", Tier::kWall},
      {"switch", Tier::kWall},
      {"towel_hanger", Tier::kWall},
      {"towel_rack", Tier::kWall},
      {"whiteboard", Tier::kWall},
      {"rifle_on_wall", Tier::kWall},
      {"surveillance_camera", Tier::kWall},
      {"table_lamp", Tier::kSurface},
      {"desk_lamp", Tier::kSurface},
      {"laptop", Tier::kSurface},
      {"computer", Tier::kSurface},
      {"monitor", Tier::kSurface},
      {"keyboard", Tier::kSurface},
      {"tv", Tier::kSurface},
      {"television", Tier::kSurface},
      {"xbox", Tier::kSurface},
      {"playstation", Tier::kSurface},
      {"picture_frame", Tier::kSurface},
      {"telephone", Tier::kSurface},
      {"cellphone", Tier::kSurface},
      {"ipad", Tier::kSurface},
      {"camera", Tier::kSurface},
      {"headphones_on_stand", Tier::kSurface},
      {"vase", Tier::kSurface},
      {"book", Tier::kSurface},
      {"books", Tier::kSurface},
      {"cup", Tier::kSurface},
      {"glass", Tier::kSurface},
      {"bottle", Tier::kSurface},
      {"jug", Tier::kSurface},
      {"candle", Tier::kSurface},
      {"bowl", Tier::kSurface},
      {"fruit_bowl", Tier::kSurface},
      {"plates", Tier::kSurface},
      {"teapot", Tier::kSurface},
      {"kettle", Tier::kSurface},
      {"coffee_kettle", Tier::kSurface},
      {"coffee_machine", Tier::kSurface},
      {"toaster", Tier::kSurface},
      {"microwave", Tier::kSurface},
      {"food_processor", Tier::kSurface},
      {"utensil_holder", Tier::kSurface},
      {"knife_rack", Tier::kSurface},
      {"soap_dish", Tier::kSurface},
      {"soap_dispenser", Tier::kSurface},
      {"toiletries", Tier::kSurface},
      {"hair_dryer", Tier::kSurface},
      {"trinket", Tier::kSurface},
      {"ornament", Tier::kSurface},
      {"plant_pot", Tier::kSurface},
  };
  const std::string name = NormalizeCategory(category);
  for (const Entry& e : kTable) {
    if (name == e.name) return e.tier;
  }
  return Tier::kFloor;
}

bool DefaultDominantForCategory(absl::string_view category) {
  const auto w = CategoryWords(category);
  for (absl::string_view d : {"bed", "desk", "table", "sofa", "couch", "dresser"}) {
    if (HasWord(w, d)) {
      // "bedside table"/"side table"/"end table" are secondaries despite the word table.
      if (HasWord(w, "bedside") || HasWord(w, "side") || HasWord(w, "end") || HasWord(w, "night")) {
        return false;
      }
      return true;
    }
  }
  if (HasWord(w, "tv") && HasWord(w, "stand")) return true;
  if (HasWord(w, "dressing")) return true;
  if (HasWord(w, "kitchen") && HasWord(w, "cabinet")) return false;
  return false;
}

void ModelCatalog::Add(Model model) {
  std::string id = model.id;
  models_.insert_or_assign(std::move(id), std::move(model));
}

const Model* ModelCatalog::Find(absl::string_view id) const {
  return base::FindOrNull(models_, id);
}

std::vector<std::string> ModelCatalog::SortedIds() const {
  std::vector<std::string> ids;
  ids.reserve(models_.size());
  for (const auto& [id, model] : models_) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

absl::Status ValidateRoom(const Room& room) {
  auto error = [&](absl::string_view field, absl::string_view what) {
    return absl::InvalidArgumentError(absl::StrFormat("room '%s': %s: %s", room.id, field, what));
  };
  if (room.id.empty()) return absl::InvalidArgumentError("room without id");
  if (room.shape.size() > kMaxRoomVertices) {
    return error("roomShape", absl::StrFormat("%d vertices exceeds the limit of %d",
                                              room.shape.size(), kMaxRoomVertices));
  }
  if (room.objects.size() > kMaxRoomObjects) {
    return error("objList", absl::StrFormat("%d objects exceeds the limit of %d",
                                            room.objects.size(), kMaxRoomObjects));
  }
  if (room.openings.size() > kMaxRoomOpenings) {
    return error("openings", absl::StrFormat("%d doors and windows exceeds the limit of %d",
                                             room.openings.size(), kMaxRoomOpenings));
  }
  if (absl::Status s = room.shape.Validate(); !s.ok()) return error("roomShape", s.message());
  if (room.shape.SignedArea() < 0) return error("roomShape", "polygon is clockwise");
  if (const geometry::Aabb2 b = room.shape.Bounds();
      b.max.x - b.min.x > kMaxRoomExtentM || b.max.z - b.min.z > kMaxRoomExtentM) {
    return error("roomShape",
                 absl::StrFormat("%.0f m x %.0f m exceeds the limit of %.0f m a side",
                                 b.max.x - b.min.x, b.max.z - b.min.z, kMaxRoomExtentM));
  }
  if (!std::isfinite(room.height) || room.height <= 0) return error("height", "must be positive");
  for (size_t i = 0; i < room.openings.size(); ++i) {
    const Opening& o = room.openings[i];
    const std::string field = absl::StrFormat("openings[%d] ('%s').bbox", i, o.id);
    if (!IsFinite(o.box.min) || !IsFinite(o.box.max)) return error(field, "not finite");
    const Vec3 size = o.box.Size();
    if (size.x < 0 || size.y < 0 || size.z < 0) return error(field, "negative size");
  }
  absl::flat_hash_set<std::string> ids;
  const double floor_area = room.shape.Area();
  for (size_t i = 0; i < room.objects.size(); ++i) {
    const Object& o = room.objects[i];
    const std::string prefix = absl::StrFormat("objects[%d]", i);
    if (o.id.empty()) return error(prefix + ".id", "empty");
    for (const auto& [field, value] :
         {std::pair<const char*, const std::string&>{".id", o.id}, {".modelId", o.model_id}}) {
      if (value.size() > kMaxIdBytes) {
        return error(prefix + field, absl::StrFormat("%d bytes exceeds the limit of %d",
                                                     value.size(), kMaxIdBytes));
      }
    }
    if (!ids.insert(o.id).second)
      return error(prefix + ".id", absl::StrFormat("duplicate id '%s'", o.id));
    if (o.model_id.empty()) return error(prefix + ".modelId", "empty");
    if (!IsFinite(o.scale) || o.scale.x <= 0 || o.scale.y <= 0 || o.scale.z <= 0) {
      return error(prefix + ".scale", "must be finite and positive");
    }
    const Transform& t = o.transform;
    if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.z) ||
        !std::isfinite(t.theta)) {
      return error(prefix + ".translate/rotate", "not finite");
    }
    if (o.local_bbox) {
      const Aabb3& b = *o.local_bbox;
      if (!IsFinite(b.min) || !IsFinite(b.max)) return error(prefix + ".bbox", "not finite");
      const Vec3 size = b.Size();
      if (size.x < 0 || size.y < 0 || size.z < 0) return error(prefix + ".bbox", "negative size");
      const double area = size.x * o.scale.x * size.z * o.scale.z;
      if (area > floor_area) {
        return error(
            prefix + ".bbox",
            absl::StrFormat("footprint %.2f m^2 exceeds floor area %.2f m^2", area, floor_area));
      }
    }
  }
  return absl::OkStatus();
}

Obb Footprint(const Aabb3& bbox, const Vec3& scale, const Transform& transform) {
  const Vec3 c = bbox.Center();
  const Vec2 local{c.x * scale.x, c.z * scale.z};
  const Vec2 world = geometry::Rotate(local, transform.theta) + Vec2{transform.x, transform.z};
  const Vec3 size = bbox.Size();
  return Obb{world, {size.x * scale.x / 2, size.z * scale.z / 2}, transform.theta};
}

double TopHeight(const Aabb3& bbox, const Vec3& scale, const Transform& transform) {
  return transform.y + bbox.max.y * scale.y;
}

Transform PoseForFootprint(const Aabb3& bbox, const Vec3& scale, Vec2 centre, double bottom,
                           double theta) {
  const Vec3 c = bbox.Center();
  const Vec2 offset = geometry::Rotate({c.x * scale.x, c.z * scale.z}, theta);
  return {centre.x - offset.x, bottom - bbox.min.y * scale.y, centre.z - offset.z, theta};
}

}  // namespace hl::scene
