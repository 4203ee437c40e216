#include "core/formats/front_house.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/status_macros.h"
#include "core/formats/internal/json.h"
#include "core/formats/sk_format.h"
#include "core/geometry/outline.h"
#include "core/scene/tiers.h"

namespace hl::formats {
namespace {

using geometry::Quaternion;
using geometry::Vec2;
using internal::FieldError;
using internal::FindMember;
using internal::JsonValue;
using scene::Vec3;

constexpr double kDefaultHeight = 2.8;  // [m] when the room has no wall or ceiling mesh
// Floor triangles of one room, over all its floor meshes and their references, at most: the
// outline's union takes time quadratic in them (a 3D-FRONT floor has tens), and a small file can
// reference one mesh many times over.
constexpr size_t kMaxFloorTriangles = 10000;

std::string Stem(absl::string_view name) {
  std::string s(name);
  if (absl::EndsWith(s, ".json")) s.resize(s.size() - 5);
  return s;
}

std::string Lower(absl::string_view s) { return absl::AsciiStrToLower(s); }

enum class MeshRole { kFloor, kDoor, kWindow, kOther };

MeshRole RoleOfMeshType(absl::string_view type) {
  if (type.empty() || type == "Floor") return MeshRole::kFloor;
  if (type == "Door" || type == "Hole" || type == "Pocket") return MeshRole::kDoor;
  if (type == "Window" || type == "BayWindow") return MeshRole::kWindow;
  return MeshRole::kOther;
}

struct Furniture {
  std::string uid;
  std::string jid;
  std::string category;
  std::optional<scene::Aabb3> bbox;  // model space
};

// Size of a furniture entry: [x, y, z] extents or {"min", "max"}.
std::optional<scene::Aabb3> FurnitureBox(const JsonValue& e) {
  for (const char* field : {"bbox", "size"}) {
    const JsonValue* v = FindMember(e, field);
    if (v == nullptr) continue;
    if (v->IsArray() && v->Size() == 3) {
      absl::StatusOr<Vec3> s = internal::ReadVec3(v, "", field);
      if (s.ok() && s->x > 0 && s->y > 0 && s->z > 0) {
        return scene::Aabb3{{-s->x / 2, 0, -s->z / 2}, {s->x / 2, s->y, s->z / 2}};
      }
    } else if (v->IsObject()) {
      absl::StatusOr<scene::Aabb3> b = internal::ReadAabb3(v, "", field);
      if (b.ok()) return *b;
    }
  }
  return std::nullopt;
}

absl::StatusOr<Quaternion> ReadQuaternion(const JsonValue* v, absl::string_view prefix,
                                          absl::string_view field) {
  Quaternion q;
  if (v == nullptr) return q;
  if (!v->IsArray() || v->Size() != 4)
    return FieldError(prefix, field, "expected a quaternion [x, y, z, w]");
  double c[4];
  for (rapidjson::SizeType i = 0; i < 4; ++i) {
    if (!(*v)[i].IsNumber() || !std::isfinite((*v)[i].GetDouble())) {
      return FieldError(prefix, field, absl::StrFormat("[%d] is not a finite number", i));
    }
    c[i] = (*v)[i].GetDouble();
  }
  const double n = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3]);
  if (n < 1e-9) return FieldError(prefix, field, "zero quaternion");
  return Quaternion{c[0] / n, c[1] / n, c[2] / n, c[3] / n};
}

// World vertices of a mesh placed by a child.
absl::StatusOr<std::vector<Vec3>> MeshVertices(const JsonValue& mesh, const Quaternion& q,
                                               const Vec3& scale, const Vec3& pos,
                                               absl::string_view prefix, absl::string_view field) {
  std::vector<Vec3> out;
  const JsonValue* xyz = FindMember(mesh, "xyz");
  if (xyz == nullptr) return out;
  if (!xyz->IsArray() || xyz->Size() % 3 != 0) {
    return FieldError(prefix, absl::StrCat(field, ".xyz"), "expected 3 numbers per vertex");
  }
  out.reserve(xyz->Size() / 3);
  for (rapidjson::SizeType i = 0; i < xyz->Size(); i += 3) {
    double c[3];
    for (int k = 0; k < 3; ++k) {
      const JsonValue& n = (*xyz)[i + k];
      if (!n.IsNumber() || !std::isfinite(n.GetDouble())) {
        return FieldError(prefix, absl::StrFormat("%s.xyz[%d]", field, i + k),
                          "not a finite number");
      }
      c[k] = n.GetDouble();
    }
    const Vec3 r = geometry::Rotate(Vec3{c[0] * scale.x, c[1] * scale.y, c[2] * scale.z}, q);
    out.push_back({r.x + pos.x, r.y + pos.y, r.z + pos.z});
  }
  return out;
}

scene::Aabb3 BoundsOf(const std::vector<Vec3>& points) {
  scene::Aabb3 b{points[0], points[0]};
  for (const Vec3& p : points) {
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y), std::min(b.min.z, p.z)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y), std::max(b.max.z, p.z)};
  }
  return b;
}

bool IsOpeningCategory(absl::string_view category, scene::OpeningKind& kind) {
  const std::string c = Lower(category);
  if (absl::StrContains(c, "window")) {
    kind = scene::OpeningKind::kWindow;
    return true;
  }
  if (absl::StrContains(c, "door")) {
    kind = scene::OpeningKind::kDoor;
    return true;
  }
  return false;
}

struct HouseIndex {
  absl::flat_hash_map<std::string, Furniture> furniture;
  absl::flat_hash_map<std::string, const JsonValue*> meshes;
};

absl::StatusOr<scene::Room> ParseRoom(const JsonValue& r, const std::string& room_id,
                                      const std::string& context, const HouseIndex& index,
                                      const FrontOptions& options, int& furniture_count) {
  const std::string prefix = absl::StrFormat("%s: room '%s'", context, room_id);
  scene::Room room;
  room.id = room_id;
  if (const JsonValue* type = FindMember(r, "type"); type != nullptr && type->IsString()) {
    room.type = type->GetString();
  }
  const JsonValue* children = FindMember(r, "children");
  if (children != nullptr && !children->IsArray())
    return FieldError(prefix, "children", "not an array");
  std::vector<std::array<Vec2, 3>> floor;
  double top = 0;
  absl::flat_hash_map<std::string, int> used_ids;
  furniture_count = 0;
  const rapidjson::SizeType n = children == nullptr ? 0 : children->Size();
  for (rapidjson::SizeType i = 0; i < n; ++i) {
    const JsonValue& c = (*children)[i];
    const std::string field = absl::StrFormat("children[%d]", i);
    if (!c.IsObject()) return FieldError(prefix, field, "not an object");
    HL_ASSIGN_OR_RETURN(const std::string ref,
                        internal::ReadString(FindMember(c, "ref"), prefix, field + ".ref"));
    Vec3 pos, scale{1, 1, 1};
    if (const JsonValue* v = FindMember(c, "pos")) {
      HL_ASSIGN_OR_RETURN(pos, internal::ReadVec3(v, prefix, field + ".pos"));
    }
    if (const JsonValue* v = FindMember(c, "scale")) {
      HL_ASSIGN_OR_RETURN(scale, internal::ReadVec3(v, prefix, field + ".scale"));
    }
    for (double s : {scale.x, scale.y, scale.z}) {
      if (s < options.min_child_scale || s > options.max_child_scale) {
        return FieldError(prefix, field + ".scale",
                          absl::StrFormat("%g outside [%g, %g]", s, options.min_child_scale,
                                          options.max_child_scale));
      }
    }
    HL_ASSIGN_OR_RETURN(const Quaternion q,
                        ReadQuaternion(FindMember(c, "rot"), prefix, field + ".rot"));

    if (auto f = index.furniture.find(ref); f != index.furniture.end()) {
      const Furniture& furniture = f->second;
      if (!furniture.bbox) continue;  // reported in catalog_errors
      scene::Transform t{pos.x, pos.y, pos.z, geometry::YawFromQuaternion(q)};
      scene::OpeningKind kind;
      if (IsOpeningCategory(furniture.category, kind)) {
        scene::Opening opening;
        opening.id = absl::StrCat(room_id, "/", field);
        opening.kind = kind;
        opening.box = WorldBbox(*furniture.bbox, scale, t);
        room.openings.push_back(opening);
        continue;
      }
      scene::Object object;
      std::string id = absl::StrCat(room_id, "/", i);
      if (const JsonValue* iid = FindMember(c, "instanceid");
          iid != nullptr && iid->IsString() && iid->GetStringLength() > 0) {
        id = iid->GetString();
      }
      if (int& seen = used_ids[id]; seen++ > 0) id = absl::StrCat(id, "#", seen - 1);
      object.id = id;
      object.model_id = furniture.jid;
      object.scale = scale;
      object.transform = t;
      object.local_bbox = furniture.bbox;
      room.objects.push_back(std::move(object));
      ++furniture_count;
      continue;
    }
    auto m = index.meshes.find(ref);
    if (m == index.meshes.end()) continue;  // refers to an invalid or unknown entry
    const JsonValue& mesh = *m->second;
    const JsonValue* type_v = FindMember(mesh, "type");
    const std::string type = type_v != nullptr && type_v->IsString() ? type_v->GetString() : "";
    const std::string mesh_field = absl::StrFormat("mesh '%s'", ref);
    HL_ASSIGN_OR_RETURN(std::vector<Vec3> verts,
                        MeshVertices(mesh, q, scale, pos, prefix, mesh_field));
    if (verts.empty()) continue;
    switch (RoleOfMeshType(type)) {
      case MeshRole::kFloor: {
        const JsonValue* faces = FindMember(mesh, "faces");
        if (faces == nullptr || !faces->IsArray() || faces->Size() % 3 != 0) {
          return FieldError(prefix, mesh_field + ".faces", "expected 3 indices per triangle");
        }
        for (rapidjson::SizeType k = 0; k < faces->Size(); k += 3) {
          std::array<Vec2, 3> tri;
          for (int j = 0; j < 3; ++j) {
            const JsonValue& idx = (*faces)[k + j];
            if (!idx.IsUint() || idx.GetUint() >= verts.size()) {
              return FieldError(prefix, absl::StrFormat("%s.faces[%d]", mesh_field, k + j),
                                "index out of range");
            }
            const Vec3& p = verts[idx.GetUint()];
            tri[j] = {p.x, p.z};
          }
          floor.push_back(tri);
        }
        if (floor.size() > kMaxFloorTriangles) {
          return FieldError(prefix, mesh_field + ".faces",
                            absl::StrFormat("the room's floor meshes have more than %d triangles",
                                            kMaxFloorTriangles));
        }
        break;
      }
      case MeshRole::kDoor:
      case MeshRole::kWindow: {
        scene::Opening opening;
        opening.id = absl::StrCat(room_id, "/", ref);
        opening.kind = RoleOfMeshType(type) == MeshRole::kDoor ? scene::OpeningKind::kDoor
                                                               : scene::OpeningKind::kWindow;
        opening.box = BoundsOf(verts);
        room.openings.push_back(opening);
        break;
      }
      case MeshRole::kOther:
        for (const Vec3& p : verts) top = std::max(top, p.y);
        break;
    }
  }
  if (floor.empty()) return FieldError(prefix, "children", "no Floor mesh");
  absl::StatusOr<geometry::Polygon> shape = geometry::UnionOutline(floor, options.weld_m);
  if (!shape.ok()) return FieldError(prefix, "floor", shape.status().message());
  room.shape = *std::move(shape);
  room.height = top > 1.0 ? top : kDefaultHeight;
  if (absl::Status s = scene::ValidateRoom(room); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(context, ": ", s.message()));
  }
  return room;
}

}  // namespace

absl::StatusOr<FrontModelInfo> ParseFrontModelInfo(absl::string_view json_text,
                                                   absl::string_view name) {
  const std::string context = absl::StrFormat("file '%s'", name);
  rapidjson::Document doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(json_text, context, doc));
  FrontModelInfo info;
  auto text_of = [](const JsonValue* v) -> std::string {
    if (v == nullptr) return "";
    if (v->IsString()) return v->GetString();
    if (v->IsInt64()) return absl::StrCat(v->GetInt64());
    return "";
  };
  if (doc.IsArray()) {
    for (const JsonValue& e : doc.GetArray()) {
      const std::string id = text_of(FindMember(e, "model_id"));
      if (id.empty()) continue;
      FrontModelEntry entry;
      entry.category = text_of(FindMember(e, "category"));
      if (entry.category.empty()) entry.category = text_of(FindMember(e, "super-category"));
      info.models[id] = std::move(entry);
    }
    return info;
  }
  if (!doc.IsObject())
    return absl::InvalidArgumentError(absl::StrCat(context, ": neither a list nor a dict"));
  for (auto it = doc.MemberBegin(); it != doc.MemberEnd(); ++it) {
    const JsonValue& e = it->value;
    if (!e.IsObject()) continue;
    FrontModelEntry entry;
    entry.category = text_of(FindMember(e, "category"));
    if (entry.category.empty()) entry.category = text_of(FindMember(e, "category_id"));
    if (const JsonValue* box = FindMember(e, "boundingBox")) {
      const JsonValue* x = FindMember(*box, "xLen");
      const JsonValue* y = FindMember(*box, "yLen");
      const JsonValue* z = FindMember(*box, "zLen");
      if (x && y && z && x->IsNumber() && y->IsNumber() && z->IsNumber() && x->GetDouble() > 0 &&
          y->GetDouble() > 0 && z->GetDouble() > 0 &&
          std::isfinite(x->GetDouble() + y->GetDouble() + z->GetDouble())) {
        entry.size = Vec3{x->GetDouble() / 100, y->GetDouble() / 100, z->GetDouble() / 100};
      }
    }
    info.models[std::string(it->name.GetString(), it->name.GetStringLength())] = std::move(entry);
  }
  return info;
}

absl::StatusOr<FrontModelInfo> ReadFrontModelInfo(const std::string& path, base::Env* env) {
  HL_ASSIGN_OR_RETURN(const std::string text, env->ReadFile(path));
  return ParseFrontModelInfo(text, internal::Basename(path));
}

absl::StatusOr<FrontHouse> ParseFrontHouse(absl::string_view json_text, absl::string_view name,
                                           const FrontModelInfo* model_info,
                                           const FrontOptions& options) {
  const std::string context = absl::StrFormat("file '%s'", name);
  rapidjson::Document doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(json_text, context, doc));
  if (!doc.IsObject())
    return absl::InvalidArgumentError(absl::StrCat(context, ": not a JSON object"));
  const JsonValue* scene_v = FindMember(doc, "scene");
  const JsonValue* rooms = scene_v == nullptr ? nullptr : FindMember(*scene_v, "room");
  if (rooms == nullptr) return FieldError(context, "scene.room", "missing");
  if (!rooms->IsArray()) return FieldError(context, "scene.room", "not an array");

  FrontHouse house;
  const JsonValue* uid = FindMember(doc, "uid");
  house.house_id = uid != nullptr && uid->IsString() ? uid->GetString() : Stem(name);
  HouseIndex index;
  if (const JsonValue* list = FindMember(doc, "furniture"); list != nullptr && list->IsArray()) {
    for (rapidjson::SizeType i = 0; i < list->Size(); ++i) {
      const JsonValue& e = (*list)[i];
      const JsonValue* valid = FindMember(e, "valid");
      if (valid != nullptr && !(valid->IsBool() && valid->GetBool())) continue;
      const JsonValue* fuid = FindMember(e, "uid");
      const JsonValue* jid = FindMember(e, "jid");
      if (fuid == nullptr || !fuid->IsString() || jid == nullptr || !jid->IsString()) {
        house.catalog_errors.push_back(
            FieldError(context, absl::StrFormat("furniture[%d]", i), "uid/jid missing"));
        continue;
      }
      Furniture f;
      f.uid = fuid->GetString();
      f.jid = jid->GetString();
      f.bbox = FurnitureBox(e);
      const FrontModelEntry* info = nullptr;
      if (model_info != nullptr) {
        if (auto it = model_info->models.find(f.jid); it != model_info->models.end())
          info = &it->second;
      }
      if (info != nullptr && !info->category.empty()) {
        f.category = info->category;
      } else if (const JsonValue* c = FindMember(e, "category"); c != nullptr && c->IsString()) {
        f.category = c->GetString();
      } else {
        f.category = "unknown";
      }
      if (!f.bbox && info != nullptr && info->size) {
        const Vec3& s = *info->size;
        f.bbox = scene::Aabb3{{-s.x / 2, 0, -s.z / 2}, {s.x / 2, s.y, s.z / 2}};
      }
      if (!f.bbox) {
        house.catalog_errors.push_back(FieldError(
            context, absl::StrFormat("furniture[%d] ('%s', model '%s')", i, f.uid, f.jid),
            "no size (bbox, size or model_info boundingBox)"));
      } else if (house.catalog.Find(f.jid) == nullptr) {
        scene::OpeningKind kind;
        if (!IsOpeningCategory(f.category, kind)) {
          house.catalog.Add({f.jid, f.category, *f.bbox, scene::DefaultTierForCategory(f.category),
                             scene::DefaultDominantForCategory(f.category)});
        }
      }
      index.furniture[f.uid] = std::move(f);
    }
  }
  if (const JsonValue* list = FindMember(doc, "mesh"); list != nullptr && list->IsArray()) {
    for (const JsonValue& m : list->GetArray()) {
      const JsonValue* muid = FindMember(m, "uid");
      if (muid != nullptr && muid->IsString()) index.meshes[muid->GetString()] = &m;
    }
  }
  for (rapidjson::SizeType i = 0; i < rooms->Size(); ++i) {
    const JsonValue& r = (*rooms)[i];
    std::string room_id = absl::StrFormat("room%d", i);
    if (const JsonValue* iid = FindMember(r, "instanceid"); iid != nullptr && iid->IsString()) {
      room_id = iid->GetString();
    }
    if (!r.IsObject()) {
      house.rooms.push_back(
          FieldError(context, absl::StrFormat("scene.room[%d]", i), "not an object"));
      continue;
    }
    int furniture = 0;
    absl::StatusOr<scene::Room> room = ParseRoom(r, room_id, context, index, options, furniture);
    if (room.ok() && furniture < options.min_furniture) {
      house.skipped.push_back({room_id, absl::StrFormat("%d furniture item(s), fewer than %d",
                                                        furniture, options.min_furniture)});
      continue;
    }
    house.rooms.push_back(std::move(room));
  }
  // Tiers from the data where the house shows them (a lamp resting on a desk, a pendant under the
  // ceiling); the category table stays for models the rooms do not show.
  std::vector<const scene::Room*> placed;
  for (const auto& room : house.rooms) {
    if (room.ok()) placed.push_back(&*room);
  }
  for (const auto& [id, tier] : scene::TiersFromRooms(placed, house.catalog)) {
    if (const scene::Model* m = house.catalog.Find(id); m != nullptr && m->tier != tier) {
      scene::Model updated = *m;
      updated.tier = tier;
      house.catalog.Add(std::move(updated));
    }
  }
  return house;
}

absl::StatusOr<FrontHouse> ReadFrontHouse(const std::string& path, const FrontModelInfo* model_info,
                                          const FrontOptions& options, base::Env* env) {
  HL_ASSIGN_OR_RETURN(const std::string text, env->ReadFile(path));
  return ParseFrontHouse(text, internal::Basename(path), model_info, options);
}

}  // namespace hl::formats
