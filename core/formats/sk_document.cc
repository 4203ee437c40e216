// WriteSkDocument: scene::Room -> SK-format JSON (see sk_format.h).
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/formats/internal/json.h"
#include "core/formats/sk_format.h"

namespace hl::formats {
namespace {

using internal::JsonAllocator;
using internal::JsonValue;
using internal::MakeString;
using internal::MakeVec3;

JsonValue Point2(double x, double z, JsonAllocator& alloc) {
  JsonValue p(rapidjson::kArrayType);
  p.PushBack(x, alloc).PushBack(z, alloc);
  return p;
}

JsonValue OpeningEntry(const scene::Opening& o, int room_index, JsonAllocator& alloc) {
  const char* kind = o.kind == scene::OpeningKind::kDoor ? "Door" : "Window";
  JsonValue e(rapidjson::kObjectType);
  e.AddMember("id", MakeString(o.id, alloc), alloc);
  e.AddMember("type", "Object", alloc);
  e.AddMember("modelId", "noUse", alloc);
  e.AddMember("coarseSemantic", JsonValue(kind, alloc), alloc);
  e.AddMember("format", JsonValue(kind, alloc), alloc);
  e.AddMember("bbox", internal::MakeAabb3(o.box, alloc), alloc);
  e.AddMember("translate", MakeVec3({0, 0, 0}, alloc), alloc);
  e.AddMember("scale", MakeVec3({1, 1, 1}, alloc), alloc);
  e.AddMember("rotate", MakeVec3({0, 0, 0}, alloc), alloc);
  e.AddMember("rotateOrder", "XYZ", alloc);
  e.AddMember("orient", 0, alloc);
  e.AddMember("roomId", room_index, alloc);
  e.AddMember("inDatabase", false, alloc);
  return e;
}

JsonValue ObjectEntry(const scene::Object& o, const scene::ModelCatalog& catalog, int room_index,
                      JsonAllocator& alloc) {
  const scene::Model* model = catalog.Find(o.model_id);
  JsonValue e(rapidjson::kObjectType);
  e.AddMember("id", MakeString(o.id, alloc), alloc);
  e.AddMember("type", "Object", alloc);
  e.AddMember("modelId", MakeString(o.model_id, alloc), alloc);
  e.AddMember("coarseSemantic", MakeString(model != nullptr ? model->category : "unknown", alloc),
              alloc);
  const std::optional<scene::Aabb3> local =
      model != nullptr ? std::optional<scene::Aabb3>(model->bbox) : o.local_bbox;
  if (local)
    e.AddMember("bbox", internal::MakeAabb3(WorldBbox(*local, o.scale, o.transform), alloc), alloc);
  const scene::Transform& t = o.transform;
  e.AddMember("translate", MakeVec3({t.x, t.y, t.z}, alloc), alloc);
  e.AddMember("scale", MakeVec3(o.scale, alloc), alloc);
  e.AddMember("rotate", MakeVec3({0, t.theta, 0}, alloc), alloc);
  e.AddMember("rotateOrder", "XYZ", alloc);
  e.AddMember("orient", t.theta, alloc);
  e.AddMember("roomId", room_index, alloc);
  e.AddMember("inDatabase", model != nullptr, alloc);
  return e;
}

}  // namespace

std::string WriteSkDocument(absl::Span<const scene::Room> rooms, const scene::ModelCatalog& catalog,
                            absl::string_view origin) {
  rapidjson::Document doc(rapidjson::kObjectType);
  JsonAllocator& alloc = doc.GetAllocator();
  scene::Aabb3 all{{1e300, 0, 1e300}, {-1e300, 0, -1e300}};
  double wall_height = 0;
  JsonValue room_list(rapidjson::kArrayType);
  for (size_t k = 0; k < rooms.size(); ++k) {
    const scene::Room& room = rooms[k];
    const int index = static_cast<int>(k);
    const geometry::Aabb2 plan = room.shape.Bounds();
    const scene::Aabb3 bounds{{plan.min.x, 0, plan.min.z}, {plan.max.x, room.height, plan.max.z}};
    all.min.x = std::min(all.min.x, bounds.min.x);
    all.min.z = std::min(all.min.z, bounds.min.z);
    all.max.x = std::max(all.max.x, bounds.max.x);
    all.max.z = std::max(all.max.z, bounds.max.z);
    all.max.y = std::max(all.max.y, room.height);
    wall_height = std::max(wall_height, room.height);

    JsonValue r(rapidjson::kObjectType);
    r.AddMember("id", MakeString(room.id, alloc), alloc);
    r.AddMember(
        "modelId",
        MakeString(absl::StrCat(room.type.empty() ? "Room" : room.type, "-", room.id), alloc),
        alloc);
    JsonValue types(rapidjson::kArrayType);
    if (!room.type.empty()) types.PushBack(MakeString(room.type, alloc), alloc);
    r.AddMember("roomTypes", types, alloc);
    r.AddMember("bbox", internal::MakeAabb3(bounds, alloc), alloc);
    r.AddMember("origin", MakeString(origin, alloc), alloc);
    r.AddMember("roomId", index, alloc);
    JsonValue shape(rapidjson::kArrayType), norms(rapidjson::kArrayType),
        orients(rapidjson::kArrayType);
    for (size_t i = 0; i < room.shape.size(); ++i) {
      const geometry::Vec2 v = room.shape.vertices()[i];
      const geometry::Vec2 n = room.shape.InwardNormal(i);
      shape.PushBack(Point2(v.x, v.z, alloc), alloc);
      norms.PushBack(Point2(n.x, n.z, alloc), alloc);
      orients.PushBack(std::atan2(n.x, n.z), alloc);
    }
    r.AddMember("roomShape", shape, alloc);
    r.AddMember("roomNorm", norms, alloc);
    r.AddMember("roomOrient", orients, alloc);
    JsonValue objects(rapidjson::kArrayType), blocks(rapidjson::kArrayType);
    for (const scene::Opening& o : room.openings) {
      objects.PushBack(OpeningEntry(o, index, alloc), alloc);
      blocks.PushBack(OpeningEntry(o, index, alloc), alloc);
    }
    for (const scene::Object& o : room.objects)
      objects.PushBack(ObjectEntry(o, catalog, index, alloc), alloc);
    r.AddMember("objList", objects, alloc);
    r.AddMember("blockList", blocks, alloc);
    room_list.PushBack(r, alloc);
  }
  if (rooms.empty()) all = scene::Aabb3{};
  doc.AddMember("origin", MakeString(origin, alloc), alloc);
  doc.AddMember(
      "id", MakeString(rooms.size() == 1 ? absl::string_view(rooms[0].id) : origin, alloc), alloc);
  doc.AddMember("bbox", internal::MakeAabb3(all, alloc), alloc);
  doc.AddMember("up", MakeVec3({0, 1, 0}, alloc), alloc);
  doc.AddMember("front", MakeVec3({0, 0, 1}, alloc), alloc);
  doc.AddMember("rooms", room_list, alloc);
  doc.AddMember("coarseWallHeight", wall_height > 0 ? wall_height : 2.8, alloc);
  return internal::ToJson(doc) + "\n";
}

}  // namespace hl::formats
