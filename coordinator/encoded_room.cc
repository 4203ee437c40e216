#include "coordinator/encoded_room.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "codec/codec.h"
#include "coordinator/room_intake.h"
#include "core/base/random.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

layout::RoomRecord RecordOf(const v1::RoomResult& result, int objects) {
  layout::RoomRecord record;
  record.file = result.file();
  record.room_id = result.room_id();
  record.layout_index = result.layout_index();
  record.ok = !result.has_error();
  record.error = result.error().message();
  record.objects = objects;
  if (record.ok) record.stats = codec::LayoutStatsFromProto(result.layout().stats());
  return record;
}

RoomShapeCheck ShapeCheckOf(const v1::Room& room) {
  RoomShapeCheck check;
  for (const v1::Object& o : room.objects()) {
    check.object_ids_digest += base::HashString(o.id());
  }
  if (room.shape_size() > 0) {
    check.min_x = check.max_x = room.shape(0).x();
    check.min_z = check.max_z = room.shape(0).z();
  }
  for (const v1::Point2& p : room.shape()) {
    check.min_x = std::min(check.min_x, p.x());
    check.max_x = std::max(check.max_x, p.x());
    check.min_z = std::min(check.min_z, p.z());
    check.max_z = std::max(check.max_z, p.z());
  }
  return check;
}

absl::Status CheckLayout(const EncodedRoom& room, const v1::RoomLayout& layout, double margin_m) {
  auto reject = [&room](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("room '", room.id, "': the worker's layout is not one of this room: ", why));
  };
  if (layout.room_id() != room.id) return reject(absl::StrCat("room_id '", layout.room_id(), "'"));
  if (layout.objects_size() != room.objects) {
    return reject(absl::StrCat(layout.objects_size(), " objects for ", room.objects));
  }
  uint64_t digest = 0;
  for (const v1::ObjectLayout& o : layout.objects()) {
    digest += base::HashString(o.object_id());
    const v1::Transform& t = o.transform();
    if (!std::isfinite(t.x()) || !std::isfinite(t.y()) || !std::isfinite(t.z()) ||
        !std::isfinite(t.theta())) {
      return reject(absl::StrCat("object '", o.object_id(), "': a coordinate is not finite"));
    }
    const v1::Box3& b = o.local_bbox();
    for (double v :
         {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()}) {
      if (!std::isfinite(v)) {
        return reject(absl::StrCat("object '", o.object_id(), "': its bbox is not finite"));
      }
    }
    if (o.placed() &&
        (t.x() < room.check.min_x - margin_m || t.x() > room.check.max_x + margin_m ||
         t.z() < room.check.min_z - margin_m || t.z() > room.check.max_z + margin_m)) {
      return reject(absl::StrCat("object '", o.object_id(), "' is placed outside the room"));
    }
  }
  if (digest != room.check.object_ids_digest) return reject("its object ids are not the room's");
  if (!std::isfinite(layout.stats().crowding())) return reject("stats.crowding is not finite");
  return absl::OkStatus();
}

EncodedRoom EncodeRoom(v1::SubmitRoom* room) {
  // Tasks carry the structured room only; the SK text stays with the job for rendering results.
  EncodedRoom encoded;
  v1::Room* structured = room->mutable_room();
  encoded.id = structured->id();
  encoded.objects = structured->objects_size();
  encoded.check = ShapeCheckOf(*structured);
  encoded.entry.set_file(room->file());
  encoded.entry.set_sk_json(std::move(*structured->mutable_sk_json()));
  structured->clear_sk_json();
  structured->SerializeToString(encoded.entry.mutable_room());
  v1::JournalRoom& e = encoded.entry;
  e.set_has_check(true);
  e.set_room_id(encoded.id);
  e.set_objects(encoded.objects);
  e.set_object_ids_digest(encoded.check.object_ids_digest);
  e.set_min_x(encoded.check.min_x);
  e.set_min_z(encoded.check.min_z);
  e.set_max_x(encoded.check.max_x);
  e.set_max_z(encoded.check.max_z);
  return encoded;
}

absl::StatusOr<EncodedRoom> DecodeRoom(const std::string& job_id, int room_index,
                                       v1::JournalRoom entry) {
  EncodedRoom room;
  if (entry.has_check()) {
    room.id = entry.room_id();
    room.objects = entry.objects();
    room.check = {entry.object_ids_digest(), entry.min_x(), entry.min_z(), entry.max_x(),
                  entry.max_z()};
  } else {
    v1::Room structured;
    if (!structured.ParseFromString(entry.room())) {
      return absl::DataLossError(absl::StrCat("journal: job '", job_id, "' room ", room_index,
                                              ": the room cannot be parsed"));
    }
    room.id = structured.id();
    room.objects = structured.objects_size();
    room.check = ShapeCheckOf(structured);
  }
  room.entry = std::move(entry);
  return room;
}

absl::Status CheckMissingHyper(const EncodedRoom& room, const v1::UnitOutcome& outcome) {
  auto reject = [&room](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(
        "room '", room.id, "': the worker's missing hyper-relations are not of this room: ", why));
  };
  v1::Room parsed;
  if (!parsed.ParseFromString(room.entry.room())) return reject("the room does not parse");
  absl::flat_hash_map<std::string, int> models;  // model id -> objects of it
  for (const v1::Object& o : parsed.objects()) ++models[o.model_id()];
  if (outcome.missing_hyper_size() > parsed.objects_size()) {
    return reject(absl::StrCat(outcome.missing_hyper_size(), " keys for ", parsed.objects_size(),
                               " objects"));
  }
  for (const v1::HyperRelationKey& key : outcome.missing_hyper()) {
    if (!models.contains(key.dominant()) || key.secondaries_size() == 0) {
      return reject(absl::StrCat("a key of dominant '", ClipForMessage(key.dominant()), "' and ",
                                 key.secondaries_size(), " secondaries"));
    }
    absl::flat_hash_map<std::string_view, int> used;
    for (const std::string& s : key.secondaries()) {
      auto it = models.find(s);
      if (it == models.end() || ++used[s] > it->second) {
        return reject(absl::StrCat("secondary '", ClipForMessage(s), "' of dominant '",
                                   ClipForMessage(key.dominant()), "'"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace hl::coordinator
