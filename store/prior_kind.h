// Prior kinds as traits (the style of Ray's GcsTable<Key, Data>): every kind of entry the store
// keeps is described once by a PriorKind, and the stores, the worker's cache, the remote client
// and the store service each have one templated path that serves every kind.
//
// A kind is a struct with
//   using Key = ...;     // what a lookup names; may view into the caller's strings
//   using Value = ...;   // the core type, immutable once stored
//   using Record = ...;  // its store.proto message: the RocksDB value and the wire form
//   static constexpr absl::string_view kName;  // table name: the RocksDB column family, the kind
//                                              // named on the wire; never renamed once stored
//   static constexpr bool kByDominant;  // encoded keys start with a dominant id and '\0' (prefix
//                                       // bloom filters; Visit filters by dominant)
//   static std::string EncodeKey(const Key&);  // the key bytes after the version prefix
//   static Key KeyOf(const Value&);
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
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "hyperlayout/v1/store.pb.h"
#include "store/internal/keys.h"

namespace hl::store {

template <typename K>
concept PriorKind = requires(const typename K::Key& key, const typename K::Value& value,
                             const typename K::Record& record) {
  { K::kName } -> std::convertible_to<absl::string_view>;
  { K::kByDominant } -> std::convertible_to<bool>;
  { K::EncodeKey(key) } -> std::same_as<std::string>;
  { K::KeyOf(value) } -> std::convertible_to<typename K::Key>;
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

// Building blocks of the kinds below.

// Keyed by one id: the id itself.
struct IdKeyed {
  using Key = absl::string_view;
  static constexpr bool kByDominant = false;
  static std::string EncodeKey(Key id) { return std::string(id); }
};

// The key of the per-pair kinds.
struct PairIds {
  absl::string_view dominant;
  absl::string_view secondary;
};

// Keyed by an ordered pair: dominant '\0' secondary.
struct PairKeyed {
  using Key = PairIds;
  static constexpr bool kByDominant = true;
  static std::string EncodeKey(const PairIds& k) {
    return absl::StrCat(k.dominant, absl::string_view("\0", 1), k.secondary);
  }
};

// Converted by store/record_convert.h (defined for the kinds below only).
template <typename V, typename R>
struct ConvertedRecord {
  using Value = V;
  using Record = R;
  static Record ToRecord(const Value& value);
  static absl::StatusOr<Value> FromRecord(const Record& record);
};

// The kinds the layout engine reads (design 4). Their names are the column families of stores
// on disk.

struct ModelKind : IdKeyed, ConvertedRecord<scene::Model, ::hyperlayout::v1::ModelRecord> {
  static constexpr absl::string_view kName = "models";
  static Key KeyOf(const Value& m) { return m.id; }
  static absl::Status Validate(const Value& m);
};

struct PairwiseKind : PairKeyed,
                      ConvertedRecord<priors::PairwisePriors, ::hyperlayout::v1::PairwiseRecord> {
  static constexpr absl::string_view kName = "pairwise";
  static Key KeyOf(const Value& p) { return {p.dominant, p.secondary}; }
  static absl::Status Validate(const Value& p);
};

struct ChainsKind : PairKeyed,
                    ConvertedRecord<priors::PatternChains, ::hyperlayout::v1::ChainsRecord> {
  static constexpr absl::string_view kName = "chains";
  static Key KeyOf(const Value& c) { return {c.dominant, c.secondary}; }
  static absl::Status Validate(const Value& c);
};

struct HyperKind : ConvertedRecord<priors::HyperRelation, ::hyperlayout::v1::HyperRecord> {
  using Key = priors::HyperKey;
  static constexpr absl::string_view kName = "hyper";
  static constexpr bool kByDominant = true;
  // Hyper-relations appear after their version is published (generation tasks write them).
  static constexpr bool kAbsentMayAppear = true;
  // dominant '\0' the secondaries sorted and joined by '\0' (any order in `key`).
  static std::string EncodeKey(const Key& key);
  static const Key& KeyOf(const Value& h) { return h.key; }
  static absl::Status Validate(const Value& h);
  // The key sorted, each hyper-prior's indices permuted alongside, prior_version = `version`.
  static absl::StatusOr<Value> Canonical(const Value& h, uint64_t version);
};

struct WallKind : IdKeyed, ConvertedRecord<priors::WallPriors, ::hyperlayout::v1::WallRecord> {
  static constexpr absl::string_view kName = "wall";
  static Key KeyOf(const Value& w) { return w.model; }  // the dominant model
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

// Implements every per-kind read of PriorSource once, as Impl::Get<Kind>(key). Impl derives from
// this class and defines
//   template <PriorKind Kind>
//   absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(const typename Kind::Key&)
//       const;
// plus version() and GetSecondaries (not a kind: the list of a dominant's pairwise keys).
// ReadFromSource is the reverse: a kind read through the core's accessor.
template <typename Impl>
class PriorSourceByKind : public priors::PriorSource {
 public:
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const final {
    return self().template Get<ModelKind>(model_id);
  }
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const final {
    return self().template Get<PairwiseKind>({dominant, secondary});
  }
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const final {
    return self().template Get<ChainsKind>({dominant, secondary});
  }
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const final {
    return self().template Get<HyperKind>(key);
  }
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const final {
    return self().template Get<WallKind>(dominant);
  }

 private:
  const Impl& self() const { return static_cast<const Impl&>(*this); }
};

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
