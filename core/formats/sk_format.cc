#include "core/formats/sk_format.h"

#include <cmath>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/status_macros.h"
#include "core/formats/internal/json.h"

namespace hl::formats {

struct SkParsedDocument {
  rapidjson::Document doc;
  size_t text_size = 0;  // of the text it was parsed from [bytes]
};

namespace {

using internal::FieldError;
using internal::FindMember;
using internal::JsonAllocator;
using internal::JsonValue;
using scene::Aabb3;
using scene::Vec3;

constexpr double kDefaultRoomHeight = 2.8;  // [m] when neither the room nor the file says

// Row-major 3x3 rotation matrix.
struct Mat3 {
  double m[3][3];
};

Mat3 Multiply(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    }
  }
  return r;
}

// Three.js Matrix4.makeRotationFromEuler for order XYZ (R = Rx * Ry * Rz).
Mat3 EulerXyzMatrix(const Vec3& e) {
  const double a = std::cos(e.x), b = std::sin(e.x);
  const double c = std::cos(e.y), d = std::sin(e.y);
  const double f_cos = std::cos(e.z), f = std::sin(e.z);
  const double ae = a * f_cos, af = a * f, be = b * f_cos, bf = b * f;
  return Mat3{{{c * f_cos, -c * f, d},
               {af + be * d, ae - bf * d, -b * c},
               {bf - ae * d, be + af * d, a * c}}};
}

// Three.js Euler.setFromRotationMatrix for order XYZ.
Vec3 EulerXyzFromMatrix(const Mat3& r) {
  const double m13 = std::clamp(r.m[0][2], -1.0, 1.0);
  Vec3 e;
  e.y = std::asin(m13);
  if (std::abs(m13) < 0.9999999) {
    e.x = std::atan2(-r.m[1][2], r.m[2][2]);
    e.z = std::atan2(-r.m[0][1], r.m[0][0]);
  } else {
    e.x = std::atan2(r.m[2][1], r.m[1][1]);
    e.z = 0;
  }
  return e;
}

Mat3 RotationY(double t) {
  const double c = std::cos(t), s = std::sin(t);
  return Mat3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}

std::string RoomPrefix(absl::string_view context, absl::string_view room_id) {
  if (context.empty()) return absl::StrFormat("room '%s'", room_id);
  return absl::StrFormat("%s: room '%s'", context, room_id);
}

std::string FileContext(absl::string_view file_name) {
  return absl::StrFormat("file '%s'", file_name);
}

std::string FileStem(absl::string_view file_name) {
  std::string stem(file_name);
  if (absl::EndsWith(stem, ".json")) stem.resize(stem.size() - 5);
  return stem;
}

enum class EntryKind { kFurniture, kDoor, kWindow, kOther };

EntryKind OpeningKindOf(const JsonValue& entry) {
  for (const char* field : {"coarseSemantic", "format"}) {
    const JsonValue* v = FindMember(entry, field);
    if (v == nullptr || !v->IsString()) continue;
    const absl::string_view s(v->GetString(), v->GetStringLength());
    if (absl::EqualsIgnoreCase(s, "door")) return EntryKind::kDoor;
    if (absl::EqualsIgnoreCase(s, "window")) return EntryKind::kWindow;
  }
  return EntryKind::kOther;
}

// objList entries: openings or furniture.
EntryKind ClassifyObjListEntry(const JsonValue& entry) {
  const EntryKind k = OpeningKindOf(entry);
  return k == EntryKind::kOther ? EntryKind::kFurniture : k;
}

// The entry's id, or `fallback` when it has none. Error when present but not a string.
absl::StatusOr<std::string> EntryId(const JsonValue& entry, absl::string_view prefix,
                                    absl::string_view field, std::string fallback) {
  const JsonValue* v = FindMember(entry, "id");
  if (v == nullptr) return fallback;
  if (v->IsString() && v->GetStringLength() > 0)
    return std::string(v->GetString(), v->GetStringLength());
  if (v->IsInt64()) return absl::StrCat(v->GetInt64());
  return FieldError(prefix, absl::StrCat(field, ".id"), "not a non-empty string");
}

std::string FurnitureFallbackId(absl::string_view room_id, size_t index) {
  return absl::StrCat(room_id, "/", index);
}

// Furniture pose and size from an objList entry.
absl::StatusOr<scene::Object> ParseFurniture(const JsonValue& e, absl::string_view prefix,
                                             absl::string_view field, std::string id) {
  scene::Object object;
  object.id = std::move(id);
  HL_ASSIGN_OR_RETURN(object.model_id, internal::ReadString(FindMember(e, "modelId"), prefix,
                                                            absl::StrCat(field, ".modelId")));
  if (object.model_id.empty()) return FieldError(prefix, absl::StrCat(field, ".modelId"), "empty");
  HL_ASSIGN_OR_RETURN(const Vec3 t, internal::ReadVec3(FindMember(e, "translate"), prefix,
                                                       absl::StrCat(field, ".translate")));
  object.transform.x = t.x;
  object.transform.y = t.y;
  object.transform.z = t.z;
  if (const JsonValue* rotate = FindMember(e, "rotate")) {
    HL_ASSIGN_OR_RETURN(const Vec3 r,
                        internal::ReadVec3(rotate, prefix, absl::StrCat(field, ".rotate")));
    // A plain yaw is taken as is (bit for bit); other forms go through the rotation matrix.
    object.transform.theta = r.x == 0 && r.z == 0 ? geometry::WrapAngle(r.y) : YawFromEulerXyz(r);
  } else if (const JsonValue* orient = FindMember(e, "orient")) {
    HL_ASSIGN_OR_RETURN(const double o,
                        internal::ReadFinite(orient, prefix, absl::StrCat(field, ".orient")));
    object.transform.theta = geometry::WrapAngle(o);
  }
  if (const JsonValue* scale = FindMember(e, "scale")) {
    HL_ASSIGN_OR_RETURN(object.scale,
                        internal::ReadVec3(scale, prefix, absl::StrCat(field, ".scale")));
    if (object.scale.x <= 0 || object.scale.y <= 0 || object.scale.z <= 0) {
      return FieldError(prefix, absl::StrCat(field, ".scale"), "must be positive");
    }
  }
  if (const JsonValue* bbox = FindMember(e, "bbox")) {
    HL_ASSIGN_OR_RETURN(const Aabb3 world,
                        internal::ReadAabb3(bbox, prefix, absl::StrCat(field, ".bbox")));
    object.local_bbox = LocalBboxFromWorld(world, object.scale, object.transform);
  }
  if (const JsonValue* c = FindMember(e, "coarseSemantic"); c != nullptr && c->IsString())
    object.category.assign(c->GetString(), c->GetStringLength());
  return object;
}

absl::StatusOr<scene::Opening> ParseOpening(const JsonValue& e, absl::string_view prefix,
                                            absl::string_view field, std::string id,
                                            EntryKind kind) {
  scene::Opening opening;
  opening.id = std::move(id);
  opening.kind = kind == EntryKind::kDoor ? scene::OpeningKind::kDoor : scene::OpeningKind::kWindow;
  HL_ASSIGN_OR_RETURN(opening.box, internal::ReadAabb3(FindMember(e, "bbox"), prefix,
                                                       absl::StrCat(field, ".bbox")));
  return opening;
}

absl::StatusOr<geometry::Polygon> ParseRoomShape(const JsonValue* v, absl::string_view prefix) {
  if (v == nullptr) return FieldError(prefix, "roomShape", "missing");
  if (!v->IsArray()) return FieldError(prefix, "roomShape", "not an array of [x, z] points");
  std::vector<geometry::Vec2> points;
  points.reserve(v->Size());
  for (rapidjson::SizeType i = 0; i < v->Size(); ++i) {
    const JsonValue& p = (*v)[i];
    const std::string field = absl::StrFormat("roomShape[%d]", i);
    if (!p.IsArray() || p.Size() != 2 || !p[0].IsNumber() || !p[1].IsNumber()) {
      return FieldError(prefix, field, "expected [x, z] numbers");
    }
    const double x = p[0].GetDouble(), z = p[1].GetDouble();
    if (!std::isfinite(x) || !std::isfinite(z)) return FieldError(prefix, field, "not finite");
    points.push_back({x, z});
  }
  geometry::Polygon polygon(std::move(points));
  if (absl::Status s = polygon.Validate(); !s.ok())
    return FieldError(prefix, "roomShape", s.message());
  return polygon.CounterClockwise();
}

// The room's id ("id" member). Missing ids are filled in by the scene reader before this runs.
absl::StatusOr<std::string> RoomId(const JsonValue& room, absl::string_view context, size_t index) {
  const std::string prefix = context.empty() ? absl::StrFormat("rooms[%d]", index)
                                             : absl::StrFormat("%s: rooms[%d]", context, index);
  if (!room.IsObject()) return absl::InvalidArgumentError(absl::StrCat(prefix, ": not an object"));
  const JsonValue* id = FindMember(room, "id");
  if (id == nullptr) return FieldError(prefix, "id", "missing");
  if (id->IsString() && id->GetStringLength() > 0)
    return std::string(id->GetString(), id->GetStringLength());
  if (id->IsInt64()) return absl::StrCat(id->GetInt64());
  return FieldError(prefix, "id", "not a non-empty string");
}

bool SameBox(const Aabb3& a, const Aabb3& b) { return a == b; }

absl::StatusOr<scene::Room> ParseRoomValue(const JsonValue& value, absl::string_view context,
                                           size_t index, double default_height) {
  HL_ASSIGN_OR_RETURN(std::string room_id, RoomId(value, context, index));
  const std::string prefix = RoomPrefix(context, room_id);
  scene::Room room;
  room.id = room_id;
  if (const JsonValue* types = FindMember(value, "roomTypes")) {
    if (!types->IsArray()) return FieldError(prefix, "roomTypes", "not an array");
    if (types->Size() > 0) {
      HL_ASSIGN_OR_RETURN(room.type, internal::ReadString(&(*types)[0], prefix, "roomTypes[0]"));
    }
  }
  HL_ASSIGN_OR_RETURN(room.shape, ParseRoomShape(FindMember(value, "roomShape"), prefix));

  room.height = default_height;
  if (const JsonValue* wall = FindMember(value, "coarseWallHeight")) {
    HL_ASSIGN_OR_RETURN(room.height, internal::ReadFinite(wall, prefix, "coarseWallHeight"));
  }
  // The room's bbox is informative only: empty rooms carry an inverted "no box" sentinel.
  if (const JsonValue* bbox = FindMember(value, "bbox")) {
    HL_ASSIGN_OR_RETURN(const Vec3 min,
                        internal::ReadVec3(FindMember(*bbox, "min"), prefix, "bbox.min"));
    HL_ASSIGN_OR_RETURN(const Vec3 max,
                        internal::ReadVec3(FindMember(*bbox, "max"), prefix, "bbox.max"));
    if (max.y - min.y > 0) room.height = max.y - min.y;
  }

  auto add_opening = [&](scene::Opening opening) {
    for (const scene::Opening& o : room.openings) {
      if (o.id == opening.id || SameBox(o.box, opening.box)) return;
    }
    room.openings.push_back(std::move(opening));
  };

  if (const JsonValue* list = FindMember(value, "objList")) {
    if (!list->IsArray()) return FieldError(prefix, "objList", "not an array");
    for (rapidjson::SizeType i = 0; i < list->Size(); ++i) {
      const JsonValue& e = (*list)[i];
      const std::string field = absl::StrFormat("objList[%d]", i);
      if (!e.IsObject()) return FieldError(prefix, field, "not an object");
      const EntryKind kind = ClassifyObjListEntry(e);
      if (kind == EntryKind::kFurniture) {
        HL_ASSIGN_OR_RETURN(std::string id,
                            EntryId(e, prefix, field, FurnitureFallbackId(room_id, i)));
        HL_ASSIGN_OR_RETURN(scene::Object object, ParseFurniture(e, prefix, field, std::move(id)));
        room.objects.push_back(std::move(object));
      } else {
        HL_ASSIGN_OR_RETURN(std::string id,
                            EntryId(e, prefix, field, absl::StrCat(room_id, "/", field)));
        HL_ASSIGN_OR_RETURN(scene::Opening opening,
                            ParseOpening(e, prefix, field, std::move(id), kind));
        add_opening(std::move(opening));
      }
    }
  }
  if (const JsonValue* list = FindMember(value, "blockList")) {
    if (!list->IsArray()) return FieldError(prefix, "blockList", "not an array");
    for (rapidjson::SizeType i = 0; i < list->Size(); ++i) {
      const JsonValue& e = (*list)[i];
      const std::string field = absl::StrFormat("blockList[%d]", i);
      if (!e.IsObject()) return FieldError(prefix, field, "not an object");
      const EntryKind kind = OpeningKindOf(e);
      if (kind == EntryKind::kOther) continue;
      HL_ASSIGN_OR_RETURN(std::string id,
                          EntryId(e, prefix, field, absl::StrCat(room_id, "/", field)));
      HL_ASSIGN_OR_RETURN(scene::Opening opening,
                          ParseOpening(e, prefix, field, std::move(id), kind));
      add_opening(std::move(opening));
    }
  }
  if (absl::Status s = scene::ValidateRoom(room); !s.ok()) {
    if (context.empty()) return s;
    return absl::InvalidArgumentError(absl::StrCat(context, ": ", s.message()));
  }
  return room;
}

// Gives a room without an id the id "<file stem>_<index>" (written back under "id").
void FillRoomId(JsonValue& room, absl::string_view file_name, size_t index, JsonAllocator& alloc) {
  if (!room.IsObject() || FindMember(room, "id") != nullptr) return;
  internal::SetMember(room, "id",
                      internal::MakeString(absl::StrCat(FileStem(file_name), "_", index), alloc),
                      alloc);
}

double DocumentWallHeight(const JsonValue& doc) {
  const JsonValue* v = FindMember(doc, "coarseWallHeight");
  if (v != nullptr && v->IsNumber() && std::isfinite(v->GetDouble()) && v->GetDouble() > 0) {
    return v->GetDouble();
  }
  return kDefaultRoomHeight;
}

JsonValue MakeStats(const scene::RoomLayout& layout, JsonAllocator& alloc) {
  const scene::LayoutStats& s = layout.stats;
  JsonValue o(rapidjson::kObjectType);
  o.AddMember("layoutIndex", layout.layout_index, alloc);
  o.AddMember("seed", static_cast<uint64_t>(layout.seed), alloc);
  o.AddMember("crowding", s.crowding, alloc);
  o.AddMember("groupingUs", static_cast<int64_t>(s.grouping_us), alloc);
  o.AddMember("priorFetchUs", static_cast<int64_t>(s.prior_fetch_us), alloc);
  o.AddMember("samplingUs", static_cast<int64_t>(s.sampling_us), alloc);
  o.AddMember("arrangingUs", static_cast<int64_t>(s.arranging_us), alloc);
  o.AddMember("totalUs", static_cast<int64_t>(s.total_us), alloc);
  o.AddMember("posesTried", static_cast<int64_t>(s.poses_tried), alloc);
  o.AddMember("groups", s.groups, alloc);
  o.AddMember("groupsDiscarded", s.groups_discarded, alloc);
  o.AddMember("objectsDiscarded", s.objects_discarded, alloc);
  o.AddMember("groupsDegraded", s.groups_degraded, alloc);
  o.AddMember("objectsAlone", s.objects_alone, alloc);
  o.AddMember("hyperUsed", s.hyper_used, alloc);
  o.AddMember("hyperMissing", s.hyper_missing, alloc);
  o.AddMember("hyperFallback", s.hyper_fallback, alloc);
  return o;
}

// Writes `transform` into the entry's translate/rotate/orient. A flat rotation becomes
// [0, theta, 0]; a tilted one keeps its tilt and turns by the change of yaw.
void WritePose(JsonValue& e, const scene::Transform& old_pose, const scene::Transform& pose,
               JsonAllocator& alloc) {
  internal::SetMember(e, "translate", internal::MakeVec3({pose.x, pose.y, pose.z}, alloc), alloc);
  Vec3 rotate{0, pose.theta, 0};
  if (const JsonValue* r = FindMember(e, "rotate"); r != nullptr && r->IsArray() &&
                                                    r->Size() == 3 && (*r)[0].IsNumber() &&
                                                    (*r)[1].IsNumber() && (*r)[2].IsNumber()) {
    const Mat3 old_m =
        EulerXyzMatrix({(*r)[0].GetDouble(), (*r)[1].GetDouble(), (*r)[2].GetDouble()});
    const bool flat = std::abs(old_m.m[1][1] - 1.0) < 1e-9;
    if (!flat) rotate = EulerXyzFromMatrix(Multiply(RotationY(pose.theta - old_pose.theta), old_m));
  }
  internal::SetMember(e, "rotate", internal::MakeVec3(rotate, alloc), alloc);
  internal::SetMember(e, "orient", JsonValue(pose.theta), alloc);
}

absl::Status RewriteRoom(JsonValue& room, const scene::RoomLayout& layout, size_t index,
                         JsonAllocator& alloc) {
  HL_ASSIGN_OR_RETURN(const std::string room_id, RoomId(room, "", index));
  const std::string prefix = RoomPrefix("", room_id);
  if (!layout.room_id.empty() && layout.room_id != room_id) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: layout is for room '%s'", prefix, layout.room_id));
  }
  absl::flat_hash_map<std::string, const scene::ObjectLayout*> by_id;
  for (const scene::ObjectLayout& o : layout.objects) {
    if (!by_id.emplace(o.object_id, &o).second) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: layout lists object '%s' twice", prefix, o.object_id));
    }
  }
  size_t used = 0;
  if (JsonValue* list = room.IsObject() && room.HasMember("objList") ? &room["objList"] : nullptr;
      list != nullptr && list->IsArray()) {
    for (rapidjson::SizeType i = 0; i < list->Size(); ++i) {
      JsonValue& e = (*list)[i];
      const std::string field = absl::StrFormat("objList[%d]", i);
      if (!e.IsObject()) return FieldError(prefix, field, "not an object");
      if (ClassifyObjListEntry(e) != EntryKind::kFurniture) continue;
      const bool had_id = FindMember(e, "id") != nullptr;
      HL_ASSIGN_OR_RETURN(std::string id,
                          EntryId(e, prefix, field, FurnitureFallbackId(room_id, i)));
      HL_ASSIGN_OR_RETURN(const scene::Object object, ParseFurniture(e, prefix, field, id));
      if (!had_id) internal::SetMember(e, "id", internal::MakeString(id, alloc), alloc);
      auto it = by_id.find(id);
      if (it == by_id.end()) {
        internal::SetMember(e, "placed", JsonValue(false), alloc);
        internal::SetMember(e, "groupId", JsonValue(), alloc);
        internal::SetMember(e, "parentId", JsonValue(), alloc);
        if (object.local_bbox) {
          internal::SetMember(e, "localBbox", internal::MakeAabb3(*object.local_bbox, alloc),
                              alloc);
        }
        continue;
      }
      ++used;
      const scene::ObjectLayout& ol = *it->second;
      if (!(ol.transform == object.transform)) WritePose(e, object.transform, ol.transform, alloc);
      internal::SetMember(e, "placed", JsonValue(ol.placed), alloc);
      internal::SetMember(e, "groupId", ol.group_id >= 0 ? JsonValue(ol.group_id) : JsonValue(),
                          alloc);
      internal::SetMember(
          e, "parentId",
          ol.parent_id.empty() ? JsonValue() : internal::MakeString(ol.parent_id, alloc), alloc);
      internal::SetMember(e, "localBbox", internal::MakeAabb3(ol.local_bbox, alloc), alloc);
    }
  }
  if (used != by_id.size()) {
    for (const scene::ObjectLayout& o : layout.objects) {
      bool found = false;
      if (const JsonValue* list = FindMember(room, "objList"); list != nullptr && list->IsArray()) {
        for (rapidjson::SizeType i = 0; i < list->Size() && !found; ++i) {
          const JsonValue* id = FindMember((*list)[i], "id");
          found = id != nullptr && id->IsString() && o.object_id == id->GetString();
        }
      }
      if (!found) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: layout names object '%s' that the room does not have", prefix, o.object_id));
      }
    }
  }
  internal::SetMember(room, "layoutStats", MakeStats(layout, alloc), alloc);
  return absl::OkStatus();
}

}  // namespace

double YawFromEulerXyz(const Vec3& rotate) {
  const Mat3 m = EulerXyzMatrix(rotate);
  // The local x axis maps to (m00, m10, m20); the design's rotation sends (1, 0) to (cos, -sin).
  return geometry::WrapAngle(std::atan2(-m.m[2][0], m.m[0][0]));
}

Aabb3 LocalBboxFromWorld(const Aabb3& world, const Vec3& scale, const scene::Transform& t) {
  const Vec3 wc = world.Center();
  const geometry::Vec2 p = geometry::Rotate({wc.x - t.x, wc.z - t.z}, -t.theta);
  const Vec3 center{p.x / scale.x, (wc.y - t.y) / scale.y, p.z / scale.z};
  const Vec3 size = world.Size();
  const double ex = size.x / 2, ez = size.z / 2;
  const double c = std::abs(std::cos(t.theta)), s = std::abs(std::sin(t.theta));
  const double det = c * c - s * s;  // cos(2 theta)
  double hx, hz;
  if (std::abs(det) >= 0.1) {
    hx = std::max(0.0, (c * ex - s * ez) / det);
    hz = std::max(0.0, (c * ez - s * ex) / det);
  } else {
    hx = hz = (ex + ez) / (2 * (c + s));
  }
  const Vec3 half{hx / scale.x, size.y / 2 / scale.y, hz / scale.z};
  return Aabb3{{center.x - half.x, center.y - half.y, center.z - half.z},
               {center.x + half.x, center.y + half.y, center.z + half.z}};
}

Aabb3 WorldBbox(const Aabb3& local, const Vec3& scale, const scene::Transform& transform) {
  const geometry::Aabb2 plan = scene::Footprint(local, scale, transform).Bounds();
  return Aabb3{{plan.min.x, transform.y + local.min.y * scale.y, plan.min.z},
               {plan.max.x, transform.y + local.max.y * scale.y, plan.max.z}};
}

absl::StatusOr<SkScene> ParseSkScene(absl::string_view json_text, absl::string_view file_name,
                                     const SkReadOptions& options) {
  const std::string context = FileContext(file_name);
  auto parsed = std::make_shared<SkParsedDocument>();
  rapidjson::Document& doc = parsed->doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(json_text, context, doc));
  parsed->text_size = json_text.size();
  if (!doc.IsObject())
    return absl::InvalidArgumentError(absl::StrCat(context, ": not a JSON object"));
  auto rooms_it = doc.FindMember("rooms");
  if (rooms_it == doc.MemberEnd()) return FieldError(context, "rooms", "missing");
  if (!rooms_it->value.IsArray()) return FieldError(context, "rooms", "not an array");
  const double default_height = DocumentWallHeight(doc);
  SkScene scene;
  scene.file_name = std::string(file_name);
  JsonValue& rooms = rooms_it->value;
  scene.rooms.reserve(rooms.Size());
  for (rapidjson::SizeType i = 0; i < rooms.Size(); ++i) {
    FillRoomId(rooms[i], file_name, i, doc.GetAllocator());
    absl::StatusOr<scene::Room> room = ParseRoomValue(rooms[i], context, i, default_height);
    if (!room.ok()) {
      scene.rooms.push_back(room.status());
      continue;
    }
    scene.rooms.push_back(
        SkRoom{*std::move(room), options.source_json ? internal::ToJson(rooms[i]) : ""});
  }
  if (options.source_json) scene.source_json = internal::ToJson(doc);
  if (options.keep_document) scene.document = std::move(parsed);
  return scene;
}

absl::StatusOr<SkScene> ReadSkFile(const std::string& path, base::Env* env,
                                   const SkReadOptions& options) {
  HL_ASSIGN_OR_RETURN(const std::string text, env->ReadFile(path));
  return ParseSkScene(text, internal::Basename(path), options);
}

absl::StatusOr<scene::Room> ParseSkRoom(absl::string_view room_json, absl::string_view context) {
  rapidjson::Document doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(room_json, context.empty() ? "room" : context, doc));
  return ParseRoomValue(doc, context, 0, kDefaultRoomHeight);
}

absl::StatusOr<std::string> WriteSkRoom(absl::string_view room_json,
                                        const scene::RoomLayout& layout) {
  rapidjson::Document doc;
  HL_RETURN_IF_ERROR(internal::ParseJson(room_json, "room", doc));
  HL_RETURN_IF_ERROR(RewriteRoom(doc, layout, 0, doc.GetAllocator()));
  return internal::ToJson(doc);
}

absl::StatusOr<std::string> WriteSkScene(const SkScene& scene,
                                         absl::Span<const scene::RoomLayout> layouts) {
  const std::string context = FileContext(scene.file_name);
  // The document is only read: the rooms that change are copied and rewritten, and the output is
  // written from the copies and the untouched rest.
  rapidjson::Document parsed_here;
  const rapidjson::Document* doc = scene.document != nullptr ? &scene.document->doc : &parsed_here;
  if (scene.document == nullptr) {
    HL_RETURN_IF_ERROR(internal::ParseJson(scene.source_json, context, parsed_here));
  }
  const JsonValue* rooms = FindMember(*doc, "rooms");
  if (!doc->IsObject() || rooms == nullptr || !rooms->IsArray()) {
    return FieldError(context, "rooms", "missing");
  }
  absl::flat_hash_map<std::string, const scene::RoomLayout*> by_room;
  for (const scene::RoomLayout& layout : layouts) {
    if (!by_room.emplace(layout.room_id, &layout).second) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: two layouts for room '%s'", context, layout.room_id));
    }
  }
  // rewritten[changed[i]] replaces rooms[i] when changed[i] >= 0: a room given its id or a layout.
  rapidjson::MemoryPoolAllocator<> alloc;
  std::vector<JsonValue> rewritten;
  std::vector<int> changed(rooms->Size(), -1);
  auto room_at = [&](rapidjson::SizeType i) -> const JsonValue& {
    return changed[i] >= 0 ? rewritten[changed[i]] : (*rooms)[i];
  };
  auto copy_of = [&](rapidjson::SizeType i) -> JsonValue& {
    if (changed[i] < 0) {
      changed[i] = static_cast<int>(rewritten.size());
      rewritten.emplace_back((*rooms)[i], alloc);
    }
    return rewritten[changed[i]];
  };
  size_t used = 0;
  for (rapidjson::SizeType i = 0; i < rooms->Size(); ++i) {
    if ((*rooms)[i].IsObject() && FindMember((*rooms)[i], "id") == nullptr) {
      FillRoomId(copy_of(i), scene.file_name, i, alloc);
    }
    absl::StatusOr<std::string> id = RoomId(room_at(i), context, i);
    if (!id.ok()) continue;
    auto it = by_room.find(*id);
    if (it == by_room.end()) continue;
    if (i < scene.rooms.size() && !scene.rooms[i].ok()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: room '%s' has a layout but was rejected: %s", context, *id,
                          scene.rooms[i].status().message()));
    }
    ++used;
    if (absl::Status s = RewriteRoom(copy_of(i), *it->second, i, alloc); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(context, ": ", s.message()));
    }
  }
  if (used != by_room.size()) {
    for (const scene::RoomLayout& layout : layouts) {
      bool found = false;
      for (rapidjson::SizeType i = 0; i < rooms->Size() && !found; ++i) {
        absl::StatusOr<std::string> id = RoomId(room_at(i), context, i);
        found = id.ok() && *id == layout.room_id;
      }
      if (!found) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s: layout for room '%s' that the file does not have", context, layout.room_id));
      }
    }
  }
  // As ToJson(document with the rooms replaced) writes it, into a buffer that mostly needs no
  // growing: about the text read plus the layout fields.
  const size_t read_size =
      scene.document != nullptr ? scene.document->text_size : scene.source_json.size();
  rapidjson::StringBuffer buffer(nullptr, read_size + read_size / 2 + 1024);
  internal::JsonWriter writer(buffer);
  writer.StartObject();
  for (auto m = doc->MemberBegin(); m != doc->MemberEnd(); ++m) {
    writer.Key(m->name.GetString(), m->name.GetStringLength());
    if (&m->value != rooms) {
      m->value.Accept(writer);
      continue;
    }
    writer.StartArray();
    for (rapidjson::SizeType i = 0; i < rooms->Size(); ++i) room_at(i).Accept(writer);
    writer.EndArray(rooms->Size());
  }
  writer.EndObject(doc->MemberCount());
  return std::string(buffer.GetString(), buffer.GetSize());
}

}  // namespace hl::formats
