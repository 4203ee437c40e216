#include "store/internal/keys.h"

#include "absl/strings/str_cat.h"

namespace hl::store::internal {
namespace {

uint32_t Fnv1a32(absl::string_view bytes) {
  uint32_t h = 2166136261u;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 16777619u;
  }
  return h;
}

}  // namespace

std::string VersionPrefix(uint64_t version) {
  std::string out(8, '\0');
  for (int i = 7; i >= 0; --i) {
    out[i] = static_cast<char>(version & 0xff);
    version >>= 8;
  }
  return out;
}

std::string ModelKey(uint64_t version, absl::string_view id) {
  return absl::StrCat(VersionPrefix(version), id);
}

std::string PairKey(uint64_t version, absl::string_view dominant, absl::string_view secondary) {
  std::string key = DominantPrefix(version, dominant);
  key.append(secondary.data(), secondary.size());
  return key;
}

std::string DominantPrefix(uint64_t version, absl::string_view dominant) {
  std::string key = VersionPrefix(version);
  key.append(dominant.data(), dominant.size());
  key.push_back('\0');
  return key;
}

absl::string_view SecondaryOf(absl::string_view pair_key, size_t prefix_size) {
  return pair_key.substr(prefix_size);
}

std::string DescribeKey(absl::string_view key) {
  if (key.size() < 8) return absl::StrCat("<short key of ", key.size(), " bytes>");
  uint64_t version = 0;
  for (int i = 0; i < 8; ++i) version = (version << 8) | static_cast<unsigned char>(key[i]);
  std::string out = absl::StrCat("v", version, "/");
  for (char c : key.substr(8)) out.push_back(c == '\0' ? '/' : c);
  return out;
}

absl::Status CheckId(absl::string_view id, absl::string_view what) {
  if (id.empty()) return absl::InvalidArgumentError(absl::StrCat(what, ": empty id"));
  if (id.find('\0') != absl::string_view::npos) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": id contains a NUL byte"));
  }
  return absl::OkStatus();
}

std::string EncodeValue(const google::protobuf::MessageLite& record) {
  std::string out = record.SerializeAsString();
  const uint32_t sum = Fnv1a32(out);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((sum >> (8 * i)) & 0xff));
  return out;
}

absl::StatusOr<absl::string_view> Payload(absl::string_view bytes, absl::string_view key) {
  if (bytes.size() < 4) {
    return absl::DataLossError(absl::StrCat("prior store value ", DescribeKey(key), ": truncated (",
                                            bytes.size(), " bytes)"));
  }
  const absl::string_view payload = bytes.substr(0, bytes.size() - 4);
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) {
    stored |= static_cast<uint32_t>(static_cast<unsigned char>(bytes[payload.size() + i]))
              << (8 * i);
  }
  if (stored != Fnv1a32(payload)) {
    return absl::DataLossError(
        absl::StrCat("prior store value ", DescribeKey(key), ": checksum mismatch"));
  }
  return payload;
}

absl::Status DecodeValue(absl::string_view bytes, absl::string_view key,
                         google::protobuf::MessageLite* record) {
  absl::StatusOr<absl::string_view> payload = Payload(bytes, key);
  if (!payload.ok()) return payload.status();
  if (!record->ParseFromArray(payload->data(), static_cast<int>(payload->size()))) {
    return absl::DataLossError(
        absl::StrCat("prior store value ", DescribeKey(key), ": record does not parse"));
  }
  return absl::OkStatus();
}

}  // namespace hl::store::internal
