// Conversions between the wire types of proto/hyperlayout/v1 and the core's value types. Used by
// the worker (which runs the engine on protos) and the coordinator (which validates submitted rooms
// and writes results). Free functions over values; thread-safe.
#pragma once

#include "absl/status/statusor.h"
#include "core/layout/engine.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "hyperlayout/v1/scene.pb.h"
#include "hyperlayout/v1/worker.pb.h"

namespace hl::codec {

namespace v1 = ::hyperlayout::v1;

// The structured fields of `proto` as a core room, validated with scene::ValidateRoom unless it is
// kTrusted (a room the coordinator validated when it was submitted). Errors are InvalidArgument
// naming the room and the field ("room 'r1': shape: ...").
enum class Validation { kCheck, kTrusted };
[[nodiscard]] absl::StatusOr<scene::Room> RoomFromProto(const v1::Room& proto,
                                                        Validation validation = Validation::kCheck);
// Fills the structured fields of `proto` (sk_json is left untouched).
void RoomToProto(const scene::Room& room, v1::Room* proto);

scene::RoomLayout RoomLayoutFromProto(const v1::RoomLayout& proto);
scene::LayoutStats LayoutStatsFromProto(const v1::LayoutStats& proto);
void RoomLayoutToProto(const scene::RoomLayout& layout, v1::RoomLayout* proto);

// Engine options of a job; unset fields keep LayoutOptions' defaults.
layout::LayoutOptions LayoutOptionsFromProto(const v1::LayoutOptions& proto);

priors::HyperKey HyperKeyFromProto(const v1::HyperRelationKey& proto);
void HyperKeyToProto(const priors::HyperKey& key, v1::HyperRelationKey* proto);

// absl <-> the int code carried in ErrorInfo (the codes are the same numbers, 1:1).
void StatusToErrorInfo(const absl::Status& status, v1::ErrorInfo* info);
absl::Status ErrorInfoToStatus(const v1::ErrorInfo& info);

}  // namespace hl::codec
