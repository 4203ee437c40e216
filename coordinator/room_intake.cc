#include "coordinator/room_intake.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "codec/codec.h"
#include "pipeline/batch.h"

namespace hl::coordinator {

namespace {

absl::Status CheckCounts(const v1::SubmitRoom& submit, const RoomLimits& limits) {
  const v1::Room& room = submit.room();
  const std::string where =
      absl::StrCat(submit.file().empty() ? "" : absl::StrCat("file '", submit.file(), "': "),
                   "room '", room.id(), "': ");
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

absl::Status NormalizeRoom(v1::SubmitRoom* submit, const RoomLimits& limits) {
  v1::Room* room = submit->mutable_room();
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
  absl::StatusOr<std::vector<std::string>> paths =
      base::ListJsonInputs(*base::Env::Default(), path);
  if (!paths.ok()) return paths.status();
  Dataset dataset;
  for (const auto& file : *paths) {
    dataset.files.push_back(std::filesystem::path(file).filename().string());
    dataset.scenes.push_back(formats::ReadSkFile(file));
  }
  return dataset;
}

absl::StatusOr<Dataset> ReadConfinedDataset(const std::string& path,
                                            const DatasetConfinement& confinement) {
  namespace fs = std::filesystem;
  if (confinement.root.empty()) {
    return absl::PermissionDeniedError(
        absl::StrCat("dataset_path '", path,
                     "': server-side datasets are off on this coordinator (no --data-root)"));
  }
  std::error_code ec;
  const fs::path root = fs::canonical(confinement.root, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("--data-root '", confinement.root, "': ", ec.message()));
  }
  // Relative paths are relative to the root. The same message for a path that does not exist
  // and one outside the root: a client learns nothing about files it may not read.
  auto refused = [&path] {
    return absl::PermissionDeniedError(
        absl::StrCat("dataset_path '", path, "': not a dataset under the data root"));
  };
  auto inside = [&root](const fs::path& p) {
    auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
    return r == root.end();
  };
  const fs::path given(path);
  const fs::path resolved = fs::canonical(given.is_absolute() ? given : root / given, ec);
  if (ec || !inside(resolved)) return refused();
  absl::StatusOr<std::vector<std::string>> listed =
      base::ListJsonInputs(*base::Env::Default(), resolved.string(), confinement.max_files);
  if (absl::IsResourceExhausted(listed.status())) {
    return absl::ResourceExhaustedError(
        absl::StrCat("dataset_path '", path, "': more than ", confinement.max_files, " files"));
  }
  if (!listed.ok()) return refused();
  Dataset dataset;
  for (const fs::path file : *listed) {
    dataset.files.push_back(file.filename().string());
    // Each file again: a link inside a folder may point out of the root.
    const fs::path real = fs::canonical(file, ec);
    if (ec || !inside(real) || !fs::is_regular_file(real, ec)) {
      dataset.scenes.push_back(absl::PermissionDeniedError(absl::StrCat(
          "file '", file.filename().string(), "': not a regular file under the data root")));
      continue;
    }
    const uintmax_t size = fs::file_size(real, ec);
    if (ec || size > confinement.max_file_bytes) {
      dataset.scenes.push_back(absl::ResourceExhaustedError(
          absl::StrCat("file '", file.filename().string(), "': larger than ",
                       confinement.max_file_bytes, " bytes")));
      continue;
    }
    dataset.scenes.push_back(formats::ReadSkFile(real.string()));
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
