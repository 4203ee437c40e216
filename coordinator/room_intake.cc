#include "coordinator/room_intake.h"

#include <memory>
#include <optional>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "codec/codec.h"
#include "pipeline/batch.h"

namespace hl::coordinator {

namespace {

// "file 'F': room 'R': ", both clipped.
std::string Where(const v1::SubmitRoom& submit) {
  return absl::StrCat(
      submit.file().empty() ? "" : absl::StrCat("file '", ClipForMessage(submit.file()), "': "),
      "room '", ClipForMessage(submit.room().id()), "': ");
}

absl::Status CheckNames(const v1::SubmitRoom& submit, const RoomLimits& limits) {
  for (const auto& [field, value] :
       {std::pair<const char*, const std::string&>{"room.id", submit.room().id()},
        {"file", submit.file()}}) {
    if (value.size() > limits.max_name_bytes) {
      return absl::InvalidArgumentError(absl::StrCat(Where(submit), field, ": ", value.size(),
                                                     " bytes exceeds the limit of ",
                                                     limits.max_name_bytes));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckCounts(const v1::SubmitRoom& submit, const RoomLimits& limits) {
  const v1::Room& room = submit.room();
  const std::string where = Where(submit);
  if (room.shape_size() > limits.max_vertices) {
    return absl::InvalidArgumentError(absl::StrCat(where, "roomShape: ", room.shape_size(),
                                                   " vertices exceeds the limit of ",
                                                   limits.max_vertices));
  }
  if (room.objects_size() + room.openings_size() > limits.max_objects) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, "objList: ", room.objects_size() + room.openings_size(),
                     " objects exceeds the limit of ", limits.max_objects));
  }
  return absl::OkStatus();
}

}  // namespace

std::string ClipForMessage(absl::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return std::string(text);
  size_t cut = max_bytes;
  // Back to the first byte of a character (continuation bytes are 10xxxxxx).
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return absl::StrCat(text.substr(0, cut), "... (", text.size(), " bytes)");
}

absl::Status NormalizeRoom(v1::SubmitRoom* submit, const RoomLimits& limits) {
  v1::Room* room = submit->mutable_room();
  if (absl::Status s = CheckNames(*submit, limits); !s.ok()) return s;
  const size_t bytes = submit->ByteSizeLong();
  if (bytes > limits.max_room_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat("room '", room->id(), "': ", bytes,
                                                     " bytes exceeds the limit of ",
                                                     limits.max_room_bytes, " bytes per room"));
  }
  // Counts first: validation is not linear in them.
  if (absl::Status s = CheckCounts(*submit, limits); !s.ok()) return s;
  // A room with structured fields is validated as such (its sk_json, if any, is only the text
  // results are written into); one given as SK text only is parsed.
  if (!room->sk_json().empty() && room->shape_size() == 0) {
    std::string context = submit->file().empty() ? "" : absl::StrCat("file '", submit->file(), "'");
    absl::StatusOr<scene::Room> parsed = formats::ParseSkRoom(room->sk_json(), context);
    if (!parsed.ok()) return parsed.status();
    // The id the client read (formats::ParseSkScene names id-less rooms after their file) wins, so
    // seeds and output files match `hyperlayout layout`'s.
    if (!room->id().empty()) parsed->id = room->id();
    codec::RoomToProto(*parsed, room);
    return CheckCounts(*submit, limits);
  }
  absl::StatusOr<scene::Room> checked = codec::RoomFromProto(*room);
  if (!checked.ok() && !submit->file().empty()) {
    return absl::Status(checked.status().code(),
                        absl::StrCat("file '", submit->file(), "': ", checked.status().message()));
  }
  return checked.status();
}

absl::StatusOr<Dataset> ReadDataset(const std::string& path) {
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open(path);
  if (!reader.ok()) return reader.status();
  Dataset dataset;
  while (std::optional<formats::DatasetItem> item = (*reader)->Next()) {
    dataset.files.push_back(std::move(item->file));
    dataset.scenes.push_back(std::move(item->scene));
  }
  return dataset;
}

std::vector<v1::SubmitRoom> DatasetRooms(const Dataset& dataset, bool with_sk_json) {
  std::vector<v1::SubmitRoom> out;
  for (size_t f = 0; f < dataset.scenes.size(); ++f) {
    if (!dataset.scenes[f].ok()) continue;
    for (const auto& room : dataset.scenes[f]->rooms) {
      if (!room.ok()) continue;
      FillSubmitRoom(dataset.files[f], *room, with_sk_json, &out.emplace_back());
    }
  }
  return out;
}

void FillSubmitRoom(const std::string& file, const formats::SkRoom& room, bool with_sk_json,
                    v1::SubmitRoom* out) {
  out->set_file(file);
  codec::RoomToProto(room.room, out->mutable_room());
  if (with_sk_json) out->mutable_room()->set_sk_json(room.source_json);
}

}  // namespace hl::coordinator
