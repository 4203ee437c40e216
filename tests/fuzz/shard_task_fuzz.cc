// What a worker decodes from the coordinator's stream: a CoordinatorMessage whose shard tasks carry
// engine options and encoded rooms (codec::LayoutOptionsFromProto, each unit's room parsed and
// checked with codec::RoomFromProto as the task runner does for rooms not marked validated) and
// whose hyper tasks carry keys (codec::HyperKeyFromProto).
#include "codec/codec.h"
#include "core/scene/scene.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  hyperlayout::v1::CoordinatorMessage message;
  if (!message.ParseFromArray(data, static_cast<int>(size))) return 0;
  for (const auto& task : message.tasks()) {
    if (task.has_hyper()) (void)codec::HyperKeyFromProto(task.hyper().key());
    if (!task.has_shard()) continue;
    const hyperlayout::v1::ShardTask& shard = task.shard();
    (void)codec::LayoutOptionsFromProto(shard.layout());
    for (const auto& unit : shard.units()) {
      hyperlayout::v1::Room encoded;
      if (!encoded.ParseFromString(unit.room())) continue;
      absl::StatusOr<scene::Room> room = codec::RoomFromProto(encoded, codec::Validation::kCheck);
      if (!room.ok()) continue;
      // What the worker sends back is encoded from the decoded room's values.
      hyperlayout::v1::Room again;
      codec::RoomToProto(*room, &again);
      absl::StatusOr<scene::Room> round = codec::RoomFromProto(again, codec::Validation::kCheck);
      fuzz::Check(round.ok(), "a valid room re-encodes to a valid room");
    }
  }
  return 0;
}
