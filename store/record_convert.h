// Conversions between the core prior types and the store.proto records: the RocksDB value encoding
// and the wire form of the store service share them. Pure functions, thread-safe.
#pragma once

#include "absl/status/statusor.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "hyperlayout/v1/store.pb.h"
#include "store/prior_store.h"

namespace hl::store {

namespace pb = ::hyperlayout::v1;

pb::ModelRecord ToRecord(const scene::Model& model);
pb::PairwiseRecord ToRecord(const priors::PairwisePriors& pairwise);
pb::ChainsRecord ToRecord(const priors::PatternChains& chains);
pb::HyperRecord ToRecord(const priors::HyperRelation& relation);
pb::WallRecord ToRecord(const priors::WallPriors& wall);
pb::MetaRecord ToRecord(const StoreMeta& meta);

// The FromRecord functions check the record's shape (array lengths, tier range, finite numbers) and
// return InvalidArgument naming the entry and the field when it is wrong; the RocksDB store turns
// that into DataLoss (a value it wrote itself cannot be malformed unless corrupted).
[[nodiscard]] absl::StatusOr<scene::Model> FromRecord(const pb::ModelRecord& record);
[[nodiscard]] absl::StatusOr<priors::PairwisePriors> FromRecord(const pb::PairwiseRecord& record);
[[nodiscard]] absl::StatusOr<priors::PatternChains> FromRecord(const pb::ChainsRecord& record);
[[nodiscard]] absl::StatusOr<priors::HyperRelation> FromRecord(const pb::HyperRecord& record);
[[nodiscard]] absl::StatusOr<priors::WallPriors> FromRecord(const pb::WallRecord& record);
[[nodiscard]] absl::StatusOr<StoreMeta> FromRecord(const pb::MetaRecord& record);

// A hyper key from its message form, canonicalised (secondaries sorted).
priors::HyperKey FromMessage(const pb::HyperKeyMessage& message);
pb::HyperKeyMessage ToMessage(const priors::HyperKey& key);

}  // namespace hl::store
