#include "coordinator/room_intake.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/layout/batch.h"
#include "worker/codec.h"

namespace hl::coordinator {

absl::Status NormalizeRoom(v1::SubmitRoom* submit, size_t max_room_bytes) {
  v1::Room* room = submit->mutable_room();
  const size_t bytes = submit->ByteSizeLong();
  if (bytes > max_room_bytes) {
    return absl::ResourceExhaustedError(absl::StrCat("room '", room->id(), "': ", bytes,
                                                     " bytes exceeds the limit of ", max_room_bytes,
                                                     " bytes per room"));
  }
  // A room with structured fields is validated as such (its sk_json, if any, is only the text
  // results are written into); one given as SK text only is parsed.
  if (!room->sk_json().empty() && room->shape_size() == 0) {
    std::string context = submit->file().empty() ? "" : absl::StrCat("file '", submit->file(), "'");
    absl::StatusOr<scene::Room> parsed = formats::ParseSkRoom(room->sk_json(), context);
    if (!parsed.ok()) return parsed.status();
    // The id the client read (formats::ParseSkScene names id-less rooms after their file) wins, so
    // seeds and output files match `hyperlayout layout`'s.
    if (!room->id().empty()) parsed->id = room->id();
    worker::RoomToProto(*parsed, room);
    return absl::OkStatus();
  }
  absl::StatusOr<scene::Room> checked = worker::RoomFromProto(*room);
  if (!checked.ok() && !submit->file().empty()) {
    return absl::Status(checked.status().code(),
                        absl::StrCat("file '", submit->file(), "': ", checked.status().message()));
  }
  return checked.status();
}

absl::StatusOr<Dataset> ReadDataset(const std::string& path) {
  absl::StatusOr<std::vector<std::string>> paths = layout::ListSkInputs(path);
  if (!paths.ok()) return paths.status();
  Dataset dataset;
  for (const auto& file : *paths) {
    dataset.files.push_back(std::filesystem::path(file).filename().string());
    dataset.scenes.push_back(formats::ReadSkFile(file));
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
  worker::RoomToProto(room.room, out->mutable_room());
  if (with_sk_json) out->mutable_room()->set_sk_json(room.source_json);
}

}  // namespace hl::coordinator
