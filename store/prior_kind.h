// Prior kinds as traits (the style of Ray's GcsTable<Key, Data>): every kind of entry the store
// keeps is described once by a PriorKind, and the stores, the worker's cache, the remote client
// and the store service each have one templated path that serves every kind.
//
// A kind is a core entry kind (priors::EntryKind, core/priors/prior_kinds.h: Key, Value, kName
// as the RocksDB column family and the kind named on the wire, kByDominant for prefix bloom
// filters and Visit, EncodeKey as the key bytes after the version prefix, KeyOf) with
//   using Record = ...;  // its store.proto message: the RocksDB value and the wire form
//   static Record ToRecord(const Value&);
//   static absl::StatusOr<Value> FromRecord(const Record&);  // InvalidArgument on a bad shape
//   static absl::Status Validate(const Value&);  // before a write: InvalidArgument naming the
//                                                // entry and the field
// and optionally
//   static absl::StatusOr<Value> Canonical(const Value&, uint64_t version);  // applied on write
//   static constexpr bool kAbsentMayAppear = true;  // absence is not remembered by caches
// Ids never contain '\0' (Validate rejects them), so encoded keys order as (version, ids...).
#pragma once

#include <concepts>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/base/status_macros.h"
#include "core/priors/prior_kinds.h"
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "hyperlayout/v1/store.pb.h"
#include "store/internal/keys.h"

namespace hl::store {

template <typename K>
concept PriorKind = priors::EntryKind<K> &&
    requires(const typename K::Value& value, const typename K::Record& record) {
  { K::ToRecord(value) } -> std::same_as<typename K::Record>;
  { K::FromRecord(record) } -> std::same_as<absl::StatusOr<typename K::Value>>;
  { K::Validate(value) } -> std::same_as<absl::Status>;
};

// Whether caches must not remember that an entry of `Kind` is absent (see CacheOptions).
template <PriorKind Kind>
constexpr bool AbsentMayAppear() {
  if constexpr (requires { Kind::kAbsentMayAppear; }) {
    return Kind::kAbsentMayAppear;
  } else {
    return false;
  }
}

// `value` as written under `version`: canonicalised when the kind asks for it.
template <PriorKind Kind>
absl::StatusOr<typename Kind::Value> CanonicalForWrite(const typename Kind::Value& value,
                                                       uint64_t version) {
  if constexpr (requires { Kind::Canonical(value, version); }) {
    return Kind::Canonical(value, version);
  } else {
    return value;
  }
}

// The full store key of `key` under `version`.
template <PriorKind Kind>
std::string StoreKey(uint64_t version, const typename Kind::Key& key) {
  return absl::StrCat(internal::VersionPrefix(version), Kind::EncodeKey(key));
}

// Decodes a record (`payload`: the serialised Record, no checksum) read under `store_key`, checks
// its shape and that its ids match the key (a value filed under the wrong key is as corrupt as a
// bad checksum). Errors: DataLoss naming the key.
template <PriorKind Kind>
absl::StatusOr<std::shared_ptr<const typename Kind::Value>> DecodeRecord(
    absl::string_view payload, absl::string_view store_key) {
  typename Kind::Record record;
  if (!record.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return absl::DataLossError(absl::StrCat("prior store value ", internal::DescribeKey(store_key),
                                            ": record does not parse"));
  }
  absl::StatusOr<typename Kind::Value> value = Kind::FromRecord(record);
  if (!value.ok()) {
    return absl::DataLossError(absl::StrCat("prior store value ", internal::DescribeKey(store_key),
                                            ": ", value.status().message()));
  }
  if (store_key.size() < 8 || Kind::EncodeKey(Kind::KeyOf(*value)) != store_key.substr(8)) {
    return absl::DataLossError(absl::StrCat("prior store value ", internal::DescribeKey(store_key),
                                            ": its ids do not match its key"));
  }
  return std::make_shared<const typename Kind::Value>(std::move(value).value());
}

// The key shapes of core/priors/prior_kinds.h, for kinds defined here and in tests.
using priors::IdKeyed;
using priors::PairIds;
using priors::PairKeyed;

// A core entry kind converted by store/record_convert.h (defined for the kinds below only).
template <priors::EntryKind Entry, typename R>
struct ConvertedRecord : Entry {
  using Record = R;
  static Record ToRecord(const typename Entry::Value& value);
  static absl::StatusOr<typename Entry::Value> FromRecord(const Record& record);
};

// The kinds the layout engine reads (design 4): the core's entries with their records.

struct ModelKind : ConvertedRecord<priors::ModelEntry, ::hyperlayout::v1::ModelRecord> {
  static absl::Status Validate(const Value& m);
};

struct PairwiseKind : ConvertedRecord<priors::PairwiseEntry, ::hyperlayout::v1::PairwiseRecord> {
  static absl::Status Validate(const Value& p);
};

struct ChainsKind : ConvertedRecord<priors::ChainsEntry, ::hyperlayout::v1::ChainsRecord> {
  static absl::Status Validate(const Value& c);
};

struct HyperKind : ConvertedRecord<priors::HyperEntry, ::hyperlayout::v1::HyperRecord> {
  static absl::Status Validate(const Value& h);
  // The key sorted, each hyper-prior's indices permuted alongside, prior_version = `version`.
  static absl::StatusOr<Value> Canonical(const Value& h, uint64_t version);
};

struct WallKind : ConvertedRecord<priors::WallEntry, ::hyperlayout::v1::WallRecord> {
  static absl::Status Validate(const Value& w);
};

// The name and key shape of a kind, for code that handles tables without their types.
struct KindInfo {
  absl::string_view name;
  bool by_dominant = false;
};
template <PriorKind... Kinds>
inline constexpr KindInfo kKindInfos[] = {KindInfo{Kinds::kName, Kinds::kByDominant}...};
// The kinds every store has (their column families exist from the first open on).
inline constexpr auto& kBuiltInKinds =
    kKindInfos<ModelKind, PairwiseKind, ChainsKind, HyperKind, WallKind>;

// Every per-kind read of PriorSource as Impl::Get<Kind>(key) over the store's kinds (see
// priors::PriorSourceByKind).
template <typename Impl>
using PriorSourceByKind =
    priors::PriorSourceByKind<Impl, ModelKind, PairwiseKind, ChainsKind, HyperKind, WallKind>;

// The entry of `Kind` read through the core's PriorSource accessor (for the kinds it has).
template <PriorKind Kind>
auto ReadFromSource(const priors::PriorSource& source, const typename Kind::Key& key) {
  if constexpr (std::is_same_v<Kind, ModelKind>) return source.GetModel(key);
  if constexpr (std::is_same_v<Kind, PairwiseKind>) {
    return source.GetPairwise(key.dominant, key.secondary);
  }
  if constexpr (std::is_same_v<Kind, ChainsKind>)
    return source.GetChains(key.dominant, key.secondary);
  if constexpr (std::is_same_v<Kind, HyperKind>) return source.GetHyper(key);
  if constexpr (std::is_same_v<Kind, WallKind>) return source.GetWall(key);
}

}  // namespace hl::store
