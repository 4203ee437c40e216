#include "coordinator/room_intake.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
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
  if (!room->sk_json().empty()) {
    std::string context = submit->file().empty() ? "" : absl::StrCat("file '", submit->file(), "'");
    absl::StatusOr<scene::Room> parsed = formats::ParseSkRoom(room->sk_json(), context);
    if (!parsed.ok()) return parsed.status();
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
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::string> files;
  if (fs::is_directory(path, ec)) {
    for (const std::string& dir : {path, (fs::path(path) / "rooms").string()}) {
      if (!fs::is_directory(dir, ec)) continue;
      std::vector<std::string> here;
      for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && absl::EndsWith(name, ".json") && name != "models.json") {
          here.push_back(entry.path().string());
        }
      }
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    }
  } else if (fs::is_regular_file(path, ec)) {
    files.push_back(path);
  } else {
    return absl::NotFoundError(absl::StrCat("dataset '", path, "': no such file or folder"));
  }
  Dataset dataset;
  for (const auto& file : files) {
    absl::StatusOr<formats::SkScene> scene = formats::ReadSkFile(file);
    if (!scene.ok()) return scene.status();
    dataset.scenes.push_back(*std::move(scene));
  }
  return dataset;
}

std::vector<v1::SubmitRoom> DatasetRooms(const Dataset& dataset, std::vector<absl::Status>* errors) {
  std::vector<v1::SubmitRoom> out;
  for (const auto& scene : dataset.scenes) {
    for (size_t i = 0; i < scene.rooms.size(); ++i) {
      v1::SubmitRoom submit;
      submit.set_file(scene.file_name);
      if (scene.rooms[i].ok()) {
        worker::RoomToProto(scene.rooms[i]->room, submit.mutable_room());
        submit.mutable_room()->set_sk_json(scene.rooms[i]->source_json);
        errors->push_back(absl::OkStatus());
      } else {
        submit.mutable_room()->set_id(absl::StrCat(scene.file_name, "#", i));
        errors->push_back(scene.rooms[i].status());
      }
      out.push_back(std::move(submit));
    }
  }
  return out;
}

}  // namespace hl::coordinator
