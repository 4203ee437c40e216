// A room laid out in this process, generating the hyper-relations it misses: what `layout`, the
// benchmarks and the tests share with the cluster, whose generation tasks give the same relations.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/layout/engine.h"
#include "core/priors/hyper_relation.h"
#include "core/priors/prior_source.h"

namespace hl::layout {

// The seed a missing hyper-relation is generated with, in-process or by a cluster task: depends on
// the key and the prior version only, so every worker generates the same relation.
uint64_t HyperSeed(const priors::HyperKey& key, uint64_t prior_version);

// LayoutRoom; in HyperMode::kWait with a `sink`, every missing hyper-relation is generated
// (GenerateHyperRelation with HyperSeed), stored with sink->PutHyper and the room retried, so the
// result is the one the cluster gives after its generation tasks. Without a sink, missing keys are
// an error (FailedPrecondition naming the room and the keys). `source` must see what `sink` writes.
[[nodiscard]] absl::StatusOr<scene::RoomLayout> LayoutRoomInProcess(
    const scene::Room& room, const priors::PriorSource& source, priors::PriorSink* sink,
    const LayoutOptions& options, const priors::HyperOptions& hyper_options, uint64_t seed);

}  // namespace hl::layout
