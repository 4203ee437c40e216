// How rooms enter a job: size limit, SK-format parsing or structured validation, and datasets read
// from the coordinator's (or the client's) file system.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/formats/sk_format.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Checks one submitted room and fills its structured fields from sk_json when it has one.
// ResourceExhausted when the room's encoding exceeds max_room_bytes; InvalidArgument naming the
// room (and file) and the field otherwise. Thread-safe (pure).
[[nodiscard]] absl::Status NormalizeRoom(v1::SubmitRoom* room, size_t max_room_bytes);

// An SK-format file, or a folder of them (its *.json files and those of its rooms/ subfolder,
// by file name; models.json is a catalog, not a scene, and skipped). Rooms that fail to parse are
// kept as errors so that their results say why.
struct Dataset {
  std::vector<formats::SkScene> scenes;  // in file order
};
[[nodiscard]] absl::StatusOr<Dataset> ReadDataset(const std::string& path);

// The rooms of `dataset` as submissions (sk_json and file set, structured fields filled). A room
// that failed to parse becomes a submission with an id only, and its error in `errors` (same
// index; OK for good rooms).
std::vector<v1::SubmitRoom> DatasetRooms(const Dataset& dataset, std::vector<absl::Status>* errors);

}  // namespace hl::coordinator
