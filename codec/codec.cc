#include "codec/codec.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace hl::codec {
namespace {

scene::Vec3 FromProto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
void ToProto(const scene::Vec3& v, v1::Vec3* p) {
  p->set_x(v.x);
  p->set_y(v.y);
  p->set_z(v.z);
}
scene::Aabb3 FromProto(const v1::Box3& b) { return {FromProto(b.min()), FromProto(b.max())}; }
void ToProto(const scene::Aabb3& b, v1::Box3* p) {
  ToProto(b.min, p->mutable_min());
  ToProto(b.max, p->mutable_max());
}
scene::Transform FromProto(const v1::Transform& t) { return {t.x(), t.y(), t.z(), t.theta()}; }
void ToProto(const scene::Transform& t, v1::Transform* p) {
  p->set_x(t.x);
  p->set_y(t.y);
  p->set_z(t.z);
  p->set_theta(t.theta);
}

}  // namespace

absl::StatusOr<scene::Room> RoomFromProto(const v1::Room& proto, Validation validation) {
  scene::Room room;
  room.id = proto.id();
  if (room.id.empty()) return absl::InvalidArgumentError("room '': id: must not be empty");
  room.type = proto.type();
  std::vector<geometry::Vec2> vertices;
  vertices.reserve(proto.shape_size());
  for (const auto& p : proto.shape()) vertices.push_back({p.x(), p.z()});
  room.shape = geometry::Polygon(std::move(vertices));
  room.height = proto.height() == 0 ? 2.8 : proto.height();
  for (int i = 0; i < proto.openings_size(); ++i) {
    const auto& o = proto.openings(i);
    scene::Opening opening;
    opening.id = o.id();
    switch (o.kind()) {
      case v1::Opening::DOOR:
        opening.kind = scene::OpeningKind::kDoor;
        break;
      case v1::Opening::WINDOW:
        opening.kind = scene::OpeningKind::kWindow;
        break;
      default:
        return absl::InvalidArgumentError(
            absl::StrCat("room '", room.id, "': openings[", i, "].kind: must be DOOR or WINDOW"));
    }
    opening.box = FromProto(o.box());
    room.openings.push_back(std::move(opening));
  }
  for (int i = 0; i < proto.objects_size(); ++i) {
    const auto& o = proto.objects(i);
    scene::Object object;
    object.id = o.id();
    object.model_id = o.model_id();
    if (object.model_id.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("room '", room.id, "': objects[", i, "].model_id: must not be empty"));
    }
    object.scale = o.has_scale() ? FromProto(o.scale()) : scene::Vec3{1, 1, 1};
    object.transform = FromProto(o.transform());
    if (o.has_local_bbox()) object.local_bbox = FromProto(o.local_bbox());
    room.objects.push_back(std::move(object));
  }
  if (validation == Validation::kCheck) {
    absl::Status valid = scene::ValidateRoom(room);
    if (!valid.ok()) return valid;
  }
  return room;
}

void RoomToProto(const scene::Room& room, v1::Room* proto) {
  proto->set_id(room.id);
  proto->set_type(room.type);
  proto->clear_shape();
  for (const auto& v : room.shape.vertices()) {
    auto* p = proto->add_shape();
    p->set_x(v.x);
    p->set_z(v.z);
  }
  proto->set_height(room.height);
  proto->clear_openings();
  for (const auto& o : room.openings) {
    auto* p = proto->add_openings();
    p->set_id(o.id);
    p->set_kind(o.kind == scene::OpeningKind::kDoor ? v1::Opening::DOOR : v1::Opening::WINDOW);
    ToProto(o.box, p->mutable_box());
  }
  proto->clear_objects();
  for (const auto& o : room.objects) {
    auto* p = proto->add_objects();
    p->set_id(o.id);
    p->set_model_id(o.model_id);
    ToProto(o.scale, p->mutable_scale());
    ToProto(o.transform, p->mutable_transform());
    if (o.local_bbox) ToProto(*o.local_bbox, p->mutable_local_bbox());
  }
}

scene::RoomLayout RoomLayoutFromProto(const v1::RoomLayout& proto) {
  scene::RoomLayout layout;
  layout.room_id = proto.room_id();
  layout.layout_index = proto.layout_index();
  layout.seed = proto.seed();
  layout.objects.reserve(proto.objects_size());
  for (const auto& o : proto.objects()) {
    scene::ObjectLayout object;
    object.object_id = o.object_id();
    object.transform = FromProto(o.transform());
    object.placed = o.placed();
    object.group_id = o.group_id();
    object.parent_id = o.parent_id();
    object.local_bbox = FromProto(o.local_bbox());
    layout.objects.push_back(std::move(object));
  }
  layout.stats = LayoutStatsFromProto(proto.stats());
  return layout;
}

scene::LayoutStats LayoutStatsFromProto(const v1::LayoutStats& s) {
  scene::LayoutStats stats;
  stats.crowding = s.crowding();
  stats.grouping_us = s.grouping_us();
  stats.prior_fetch_us = s.prior_fetch_us();
  stats.sampling_us = s.sampling_us();
  stats.arranging_us = s.arranging_us();
  stats.total_us = s.total_us();
  stats.poses_tried = s.poses_tried();
  stats.groups = s.groups();
  stats.groups_discarded = s.groups_discarded();
  stats.objects_discarded = s.objects_discarded();
  stats.groups_degraded = s.groups_degraded();
  stats.objects_alone = s.objects_alone();
  stats.hyper_used = s.hyper_used();
  stats.hyper_missing = s.hyper_missing();
  stats.hyper_fallback = s.hyper_fallback();
  return stats;
}

void RoomLayoutToProto(const scene::RoomLayout& layout, v1::RoomLayout* proto) {
  proto->set_room_id(layout.room_id);
  proto->set_layout_index(layout.layout_index);
  proto->set_seed(layout.seed);
  proto->clear_objects();
  for (const auto& o : layout.objects) {
    auto* p = proto->add_objects();
    p->set_object_id(o.object_id);
    ToProto(o.transform, p->mutable_transform());
    p->set_placed(o.placed);
    p->set_group_id(o.group_id);
    p->set_parent_id(o.parent_id);
    ToProto(o.local_bbox, p->mutable_local_bbox());
  }
  auto* s = proto->mutable_stats();
  s->set_crowding(layout.stats.crowding);
  s->set_grouping_us(layout.stats.grouping_us);
  s->set_prior_fetch_us(layout.stats.prior_fetch_us);
  s->set_sampling_us(layout.stats.sampling_us);
  s->set_arranging_us(layout.stats.arranging_us);
  s->set_total_us(layout.stats.total_us);
  s->set_poses_tried(layout.stats.poses_tried);
  s->set_groups(layout.stats.groups);
  s->set_groups_discarded(layout.stats.groups_discarded);
  s->set_objects_discarded(layout.stats.objects_discarded);
  s->set_groups_degraded(layout.stats.groups_degraded);
  s->set_objects_alone(layout.stats.objects_alone);
  s->set_hyper_used(layout.stats.hyper_used);
  s->set_hyper_missing(layout.stats.hyper_missing);
  s->set_hyper_fallback(layout.stats.hyper_fallback);
}

layout::LayoutOptions LayoutOptionsFromProto(const v1::LayoutOptions& proto) {
  layout::LayoutOptions options;
  switch (proto.hyper()) {
    case v1::HYPER_FALLBACK:
      options.hyper = layout::HyperMode::kFallback;
      break;
    case v1::HYPER_OFF:
      options.hyper = layout::HyperMode::kOff;
      break;
    default:
      options.hyper = layout::HyperMode::kWait;
  }
  if (proto.has_door_clearance_m()) options.door_clearance_m = proto.door_clearance_m();
  if (proto.has_window_clearance_m()) options.window_clearance_m = proto.window_clearance_m();
  if (proto.has_max_density_level()) options.max_density_level = proto.max_density_level();
  if (proto.has_wall_gap_m()) options.wall_gap_m = proto.wall_gap_m();
  if (proto.has_group_gap_m()) options.group_gap_m = proto.group_gap_m();
  return options;
}

priors::HyperKey HyperKeyFromProto(const v1::HyperRelationKey& proto) {
  return priors::HyperKey::Make(
      proto.dominant(),
      std::vector<std::string>(proto.secondaries().begin(), proto.secondaries().end()));
}

void HyperKeyToProto(const priors::HyperKey& key, v1::HyperRelationKey* proto) {
  proto->set_dominant(key.dominant);
  proto->clear_secondaries();
  for (const auto& s : key.secondaries) proto->add_secondaries(s);
}

void StatusToErrorInfo(const absl::Status& status, v1::ErrorInfo* info) {
  info->set_code(static_cast<int>(status.code()));
  info->set_message(std::string(status.message()));
}

absl::Status ErrorInfoToStatus(const v1::ErrorInfo& info) {
  return absl::Status(static_cast<absl::StatusCode>(info.code()), info.message());
}

}  // namespace hl::codec
