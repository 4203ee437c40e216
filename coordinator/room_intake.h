// How rooms enter a job: size limit, SK-format parsing or structured validation, and datasets read
// from the coordinator's (or the client's) file system.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/formats/dataset_reader.h"
#include "core/formats/sk_format.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// What one submitted room may hold.
struct RoomLimits {
  size_t max_room_bytes = size_t{4} << 20;  // its encoding. [bytes]
  int max_vertices = 1000;                  // of the floor polygon
  int max_objects = 500;                    // furniture, doors and windows
  // Of the room's id and of its file name: they are copied into every result of the room (one per
  // layout). A refused room's results carry them clipped (ClipForMessage). [bytes]
  size_t max_name_bytes = 8192;
};

// `text` for quoting in a message: whole when at most `max_bytes`, else its first bytes (cut at a
// UTF-8 character) and "... (N bytes)", so that what a client sent cannot make a message, or the
// results that carry it, any larger.
std::string ClipForMessage(absl::string_view text, size_t max_bytes = 256);

// Checks one submitted room. A room with structured fields (a shape) is validated as given; one
// with sk_json only is parsed and its structured fields filled.
// ResourceExhausted when the room's encoding exceeds max_room_bytes; InvalidArgument naming the
// room (and file) and the field otherwise (also above a count or name limit). Messages quote the
// id and file clipped (ClipForMessage). Thread-safe (pure).
[[nodiscard]] absl::Status NormalizeRoom(v1::SubmitRoom* room, const RoomLimits& limits);

// The SK-format inputs of `path` (the file or a folder's *.json files by name, as `hyperlayout
// layout` reads them, or a .jsonl file's lines: formats::DatasetReader::Open), all at once, for a
// client that sends them; a server-side dataset is read a document at a time
// (formats::DatasetReader). A file that cannot be read stays as its error, a room that cannot be
// parsed as its error inside the scene, so that their results say why.
struct Dataset {
  std::vector<std::string> files;                        // file names (no folder)
  std::vector<absl::StatusOr<formats::SkScene>> scenes;  // scenes[i] read from files[i]
};
[[nodiscard]] absl::StatusOr<Dataset> ReadDataset(const std::string& path);

// The parseable rooms of `dataset` as submissions (file and structured fields set, and sk_json
// when `with_sk_json`: only results that carry SK text need it), in file order then room order.
std::vector<v1::SubmitRoom> DatasetRooms(const Dataset& dataset, bool with_sk_json);
// One of them: `room` of file `file` into `out`.
void FillSubmitRoom(const std::string& file, const formats::SkRoom& room, bool with_sk_json,
                    v1::SubmitRoom* out);

}  // namespace hl::coordinator
