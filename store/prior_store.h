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
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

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
class PriorStore : public priors::PriorSource, public priors::PriorSink {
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
  [[nodiscard]] virtual absl::Status Write(const WriteBatch& batch) = 0;

  // Single-entry writes under the current version.
  [[nodiscard]] absl::Status PutModel(const scene::Model& model);
  [[nodiscard]] absl::Status PutModels(absl::Span<const scene::Model> models);
  [[nodiscard]] absl::Status PutPairwise(const priors::PairwisePriors& pairwise);
  [[nodiscard]] absl::Status PutChains(const priors::PatternChains& chains);
  [[nodiscard]] absl::Status PutWall(const priors::WallPriors& wall);
  // PriorSink: written under relation.prior_version, or the current version when that is 0. The
  // key is canonicalised (secondaries sorted, each hyper-prior's indices permuted alongside).
  [[nodiscard]] absl::Status PutHyper(const priors::HyperRelation& relation) override;

  // Iteration over the current version, deterministic order (see Visitor). An empty `dominant`
  // visits all entries, otherwise those whose dominant (or model, for walls) equals it.
  [[nodiscard]] virtual absl::Status VisitModels(const Visitor<scene::Model>& visit) const = 0;
  [[nodiscard]] virtual absl::Status VisitPairwise(
      absl::string_view dominant, const Visitor<priors::PairwisePriors>& visit) const = 0;
  [[nodiscard]] virtual absl::Status VisitChains(
      absl::string_view dominant, const Visitor<priors::PatternChains>& visit) const = 0;
  [[nodiscard]] virtual absl::Status VisitHyper(
      absl::string_view dominant, const Visitor<priors::HyperRelation>& visit) const = 0;
  [[nodiscard]] virtual absl::Status VisitWalls(absl::string_view dominant,
                                                const Visitor<priors::WallPriors>& visit) const = 0;

  // Counts of the current version (walks the whole version: for tools, not for the hot path).
  [[nodiscard]] absl::StatusOr<StoreStats> Stats() const;
};

// Returns `relation` with its key sorted and every hyper-prior's indices permuted to match.
// InvalidArgument when a hyper-prior's length differs from the number of secondaries.
[[nodiscard]] absl::StatusOr<priors::HyperRelation> CanonicalHyperRelation(
    const priors::HyperRelation& relation);

// The in-memory fake: same semantics as the RocksDB store, nothing persisted. Thread-safe.
std::unique_ptr<PriorStore> NewMemoryStore();

}  // namespace hl::store
