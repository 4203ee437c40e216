// The prior store (design 4): the PriorStore interface, its write batch, meta and statistics.
//
// Versions. Every entry is stored under a prior version (a uint64 that is part of every key). A
// store serves one version at a time, the *current* version recorded in meta; reads and hyper
// writes address it, entries of other versions are invisible. Learning writes a complete new
// version (previous current + 1, see WriteLearnedPriors) in batches and only then publishes it with
// PutMeta, so readers never see a half-written version and the old one stays readable until then.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/base/status_macros.h"
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"
#include "store/internal/keys.h"
#include "store/prior_kind.h"

namespace hl::store {

// What a version was learnt from. Strings are free-form (the learner's parameters as "k=v ...",
// a digest of the corpus) and only reported, never interpreted.
struct StoreMeta {
  uint64_t version = 0;  // 0: an empty store that has never been published
  std::string learn_params;
  std::string corpus_digest;
};

// Entries written together (atomically in RocksDB) under one version. Plain values, confined to
// the thread that fills it.
struct WriteBatch {
  uint64_t version = 0;
  std::vector<scene::Model> models;
  std::vector<priors::PairwisePriors> pairwise;
  std::vector<priors::PatternChains> chains;
  std::vector<priors::HyperRelation> hyper;  // keys canonicalised on write
  std::vector<priors::WallPriors> walls;

  size_t size() const {
    return models.size() + pairwise.size() + chains.size() + hyper.size() + walls.size();
  }
  void Clear();
};

// One pairwise prior as listed by `priors stats`.
struct PairCount {
  std::string dominant;
  std::string secondary;
  uint32_t count = 0;    // samples kept (the priors)
  uint32_t removed = 0;  // samples DPC removed
};

// Counts of the current version.
struct StoreStats {
  StoreMeta meta;
  uint64_t models = 0;
  uint64_t pairwise = 0;
  uint64_t pairwise_samples = 0;
  uint64_t chains = 0;
  uint64_t hyper = 0;
  uint64_t wall = 0;
  std::vector<PairCount> pairs;  // ordered by (dominant, secondary), bytewise
};

// Visitors see entries of the current version in key order: bytewise by model id, then by
// secondary id (hyper: by dominant then the sorted secondaries). Returning an error stops the walk
// and is passed through.
template <typename T>
using Visitor = std::function<absl::Status(const T&)>;

// A prior store. Implementations are thread-safe: any number of concurrent readers and writers.
// Every kind takes one path (prior_kind.h): typed reads, writes and walks are templates here over
// the implementation's raw tables (one per kind, named PriorKind::kName, keys as StoreKey builds
// them, values as internal::EncodeValue writes them).
class PriorStore : public PriorSourceByKind<PriorStore>, public priors::PriorSink {
 public:
  // The current version (see the file comment).
  uint64_t version() const override = 0;

  [[nodiscard]] virtual absl::StatusOr<StoreMeta> GetMeta() const = 0;
  // Publishes meta.version as the current version together with its meta. meta.version must be
  // non-zero.
  [[nodiscard]] virtual absl::Status PutMeta(const StoreMeta& meta) = 0;

  // Reserves a fresh version for a new learning run: 1 + the highest version ever reserved or
  // published in this store, persisted before it is returned, so a run that died half-way never
  // shares its version (and its leftover entries) with the next one.
  [[nodiscard]] virtual absl::StatusOr<uint64_t> AllocateVersion() = 0;

  // Deletes every entry of the versions below `version` (older versions are never served again
  // once a newer one is published). The current version must not be below `version`.
  [[nodiscard]] virtual absl::Status DropVersionsBelow(uint64_t version) = 0;

  // Writes every entry of `batch` under batch.version (0: the current version), atomically.
  // Entries with the same key replace each other.
  [[nodiscard]] absl::Status Write(const WriteBatch& batch);

  // The entry of `Kind` under `key` in the current version; OK nullptr when absent.
  template <PriorKind Kind>
  [[nodiscard]] absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(
      const typename Kind::Key& key) const {
    const std::string store_key = StoreKey<Kind>(version(), key);
    std::string value;
    HL_ASSIGN_OR_RETURN(const bool found, ReadRaw(Kind::kName, store_key, &value));
    if (!found) return std::shared_ptr<const typename Kind::Value>();
    HL_ASSIGN_OR_RETURN(const absl::string_view payload, internal::Payload(value, store_key));
    return DecodeRecord<Kind>(payload, store_key);
  }

  // Writes `values` of `Kind` under `version` (0: the current version), atomically.
  template <PriorKind Kind>
  [[nodiscard]] absl::Status Put(absl::Span<const typename Kind::Value> values,
                                 uint64_t version = 0) {
    HL_RETURN_IF_ERROR(CheckWritable());
    const uint64_t v = version != 0 ? version : this->version();
    std::vector<RawEntry> entries;
    HL_RETURN_IF_ERROR(AppendEntries<Kind>(values, v, &entries));
    return WriteRaw(entries);
  }

  // Single-entry writes under the current version.
  [[nodiscard]] absl::Status PutModel(const scene::Model& model);
  [[nodiscard]] absl::Status PutModels(absl::Span<const scene::Model> models);
  [[nodiscard]] absl::Status PutPairwise(const priors::PairwisePriors& pairwise);
  [[nodiscard]] absl::Status PutChains(const priors::PatternChains& chains);
  [[nodiscard]] absl::Status PutWall(const priors::WallPriors& wall);
  // PriorSink: written under the current version when relation.prior_version is it or 0; one of
  // an older version is dropped (OK: that version is no longer served), one of a newer version is
  // FailedPrecondition (it is not published: learning writes it whole). The key is canonicalised
  // (secondaries sorted, each hyper-prior's indices permuted alongside).
  [[nodiscard]] absl::Status PutHyper(const priors::HyperRelation& relation) override;

  // Secondary ids that have pairwise priors with `dominant`, sorted ascending.
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;

  // Iteration over the current version, deterministic order (see Visitor). An empty `dominant`
  // visits all entries of `Kind`, otherwise those whose dominant (the key itself, for kinds not
  // keyed by dominant) equals it.
  template <PriorKind Kind>
  [[nodiscard]] absl::Status Visit(absl::string_view dominant,
                                   const Visitor<typename Kind::Value>& visit) const {
    if constexpr (!Kind::kByDominant &&
                  std::is_constructible_v<typename Kind::Key, absl::string_view>) {
      if (!dominant.empty()) {
        HL_ASSIGN_OR_RETURN(auto entry, Get<Kind>(typename Kind::Key(dominant)));
        return entry ? visit(*entry) : absl::OkStatus();
      }
    }
    const std::string prefix = dominant.empty() ? internal::VersionPrefix(version())
                                                : internal::DominantPrefix(version(), dominant);
    return ScanRaw(Kind::kName, prefix, !dominant.empty(),
                   [&](absl::string_view key, absl::string_view value) -> absl::Status {
                     HL_ASSIGN_OR_RETURN(const absl::string_view payload,
                                         internal::Payload(value, key));
                     HL_ASSIGN_OR_RETURN(auto entry, DecodeRecord<Kind>(payload, key));
                     return visit(*entry);
                   });
  }

  // Counts of the current version (walks the whole version: for tools, not for the hot path).
  [[nodiscard]] absl::StatusOr<StoreStats> Stats() const;

  // The raw tables. `table` is a PriorKind::kName; a table never written holds nothing.
  struct RawEntry {
    absl::string_view table;
    std::string key;
    std::string value;
  };
  using RawVisitor = std::function<absl::Status(absl::string_view key, absl::string_view value)>;
  // Sets *value and returns true when `key` is present.
  [[nodiscard]] virtual absl::StatusOr<bool> ReadRaw(absl::string_view table,
                                                     const std::string& key,
                                                     std::string* value) const = 0;
  // Visits the entries whose key starts with `prefix`, in key order. `by_dominant`: the prefix is
  // a DominantPrefix (lets RocksDB use its prefix filters). The visitor may call back into the
  // store.
  [[nodiscard]] virtual absl::Status ScanRaw(absl::string_view table, const std::string& prefix,
                                             bool by_dominant, const RawVisitor& visit) const = 0;

 protected:
  // Writes `entries` atomically.
  [[nodiscard]] virtual absl::Status WriteRaw(absl::Span<const RawEntry> entries) = 0;
  // FailedPrecondition when the store refuses writes (checked before validation).
  [[nodiscard]] virtual absl::Status CheckWritable() const { return absl::OkStatus(); }

 private:
  template <PriorKind Kind>
  static absl::Status AppendEntries(absl::Span<const typename Kind::Value> values, uint64_t v,
                                    std::vector<RawEntry>* entries) {
    for (const auto& value : values) HL_RETURN_IF_ERROR(Kind::Validate(value));
    for (const auto& value : values) {
      HL_ASSIGN_OR_RETURN(const typename Kind::Value canonical, CanonicalForWrite<Kind>(value, v));
      entries->push_back({Kind::kName, StoreKey<Kind>(v, Kind::KeyOf(canonical)),
                          internal::EncodeValue(Kind::ToRecord(canonical))});
    }
    return absl::OkStatus();
  }
};

// Returns `relation` with its key sorted and every hyper-prior's indices permuted to match.
// InvalidArgument when a hyper-prior's length differs from the number of secondaries.
[[nodiscard]] absl::StatusOr<priors::HyperRelation> CanonicalHyperRelation(
    const priors::HyperRelation& relation);

// OK when `store` serves a published version; else FailedPrecondition naming `path`: a store none
// of whose learning runs finished holds no priors a reader sees, and layouts read from it would be
// laid out without any.
[[nodiscard]] absl::Status CheckPublished(const PriorStore& store, absl::string_view path);

// The in-memory fake: same semantics as the RocksDB store, nothing persisted. Thread-safe.
std::unique_ptr<PriorStore> NewMemoryStore();

}  // namespace hl::store
