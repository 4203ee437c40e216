// What crosses the client -> coordinator trust boundary: one SubmitJobRequest message of the
// SubmitJob stream (a SubmitRoom or a RoomBatch; LayoutRoom sends one SubmitRoom the same way),
// each room validated by coordinator::NormalizeRoom with the service's default size limit and,
// when accepted, encoded (coordinator::EncodeRoom) as the scheduler stores and dispatches it.
// Workers trust rooms the coordinator accepted (ShardTask.rooms_validated), so an accepted room
// must decode and validate on the worker side, and its SK text (if any) must render.
#include <vector>

#include "codec/codec.h"
#include "coordinator/room_intake.h"
#include "coordinator/scheduler.h"
#include "coordinator/services.h"
#include "core/formats/sk_format.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

void Intake(hl::coordinator::v1::SubmitRoom* submit) {
  using namespace hl;
  const coordinator::RoomLimits limit;
  if (!coordinator::NormalizeRoom(submit, limit).ok()) return;
  coordinator::EncodedRoom encoded = coordinator::EncodeRoom(submit);
  hyperlayout::v1::Room decoded;
  fuzz::Check(decoded.ParseFromString(encoded.entry.room()), "an encoded room parses");
  absl::StatusOr<scene::Room> room = codec::RoomFromProto(decoded, codec::Validation::kCheck);
  fuzz::Check(room.ok(), "a room the coordinator accepted validates on the worker");
  if (!encoded.entry.sk_json().empty()) {
    (void)formats::WriteSkRoom(encoded.entry.sk_json(), fuzz::LayoutOf(*room));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hyperlayout::v1::SubmitJobRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  if (request.has_room()) Intake(request.mutable_room());
  for (auto& room : *request.mutable_rooms()->mutable_rooms()) Intake(&room);
  return 0;
}
