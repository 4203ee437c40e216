// A room as the coordinator keeps it for a job (encoded once, sent to workers as it is), what a
// worker's layout of it must agree with, and the stats record of its result.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/layout/crowding_stats.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "hyperlayout/v1/journal.pb.h"
#include "hyperlayout/v1/worker.pb.h"

namespace hl::coordinator {

// The stats record of one result (`objects`: the room's object count).
layout::RoomRecord RecordOf(const hyperlayout::v1::RoomResult& result, int objects);

// What a worker's layout of a room must agree with (CheckLayout): a digest of the room's object
// ids and the bounds of its floor.
struct RoomShapeCheck {
  uint64_t object_ids_digest = 0;  // order-independent (a sum of per-id stable hashes)
  double min_x = 0, min_z = 0, max_x = 0, max_z = 0;
};
RoomShapeCheck ShapeCheckOf(const hyperlayout::v1::Room& room);

// A room as a job keeps it: encoded once (on the thread that received it), sent to workers as it
// is.
struct EncodedRoom {
  std::string id;
  int objects = 0;
  RoomShapeCheck check;
  hyperlayout::v1::JournalRoom entry;  // room (serialized, without sk_json), file, sk_json, check
};
// `*room` encoded: its sk_json (moved out of `*room`) apart, the rest of the room serialized.
EncodedRoom EncodeRoom(hyperlayout::v1::SubmitRoom* room);
// A room as the journal gave it back. DataLoss naming job and room when its bytes are no room.
[[nodiscard]] absl::StatusOr<EncodedRoom> DecodeRoom(const std::string& job_id, int room_index,
                                                     hyperlayout::v1::JournalRoom entry);

// InvalidArgument unless `layout` is a layout of `room`: its id, each of its objects exactly once,
// finite numbers, and every placed object within `margin_m` of the floor's bounds.
[[nodiscard]] absl::Status CheckLayout(const EncodedRoom& room,
                                       const hyperlayout::v1::RoomLayout& layout,
                                       double margin_m = 1.0);

// InvalidArgument unless every hyper-relation key `outcome` says the room waits for could be one
// of the room's: a dominant and secondaries that are models of its objects (each secondary at
// most as often as the room has it), and no more keys than the room has objects. The keys start
// generation tasks cluster-wide, whose work grows with their secondaries.
[[nodiscard]] absl::Status CheckMissingHyper(const EncodedRoom& room,
                                             const hyperlayout::v1::UnitOutcome& outcome);

}  // namespace hl::coordinator
