// Key and value encoding shared by the store implementations, so that the fake and RocksDB iterate
// in the same order. Keys: 8-byte big-endian prior version, then the ids separated by '\0' (ids
// never contain '\0'; writes reject such ids). Bytewise order of keys = (version, ids...) order.
// Values: a store.proto record followed by a 4-byte little-endian FNV-1a checksum of it, so a
// damaged value is reported as DataLoss instead of being parsed into wrong priors.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "google/protobuf/message_lite.h"

namespace hl::store::internal {

std::string VersionPrefix(uint64_t version);
// version + id (models, wall).
std::string ModelKey(uint64_t version, absl::string_view id);
// version + dominant + '\0' + secondary (pairwise, chains).
std::string PairKey(uint64_t version, absl::string_view dominant, absl::string_view secondary);
// version + dominant + '\0': the common prefix of all pair and hyper keys of `dominant`.
std::string DominantPrefix(uint64_t version, absl::string_view dominant);

// The secondary id of a pair key whose dominant prefix is `prefix_size` bytes long.
absl::string_view SecondaryOf(absl::string_view pair_key, size_t prefix_size);
// Printable form of a key for error messages ("v3/104/s__574").
std::string DescribeKey(absl::string_view key);

// InvalidArgument unless `id` is non-empty and free of '\0'; `what` names it in the message.
absl::Status CheckId(absl::string_view id, absl::string_view what);

std::string EncodeValue(const google::protobuf::MessageLite& record);
// The record bytes of a value EncodeValue wrote. DataLoss naming `key` when the value is truncated
// or fails its checksum.
absl::StatusOr<absl::string_view> Payload(absl::string_view bytes, absl::string_view key);
// DataLoss naming `key` when the checksum or the record does not parse.
absl::Status DecodeValue(absl::string_view bytes, absl::string_view key,
                         google::protobuf::MessageLite* record);

}  // namespace hl::store::internal
