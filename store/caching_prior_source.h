// The worker-side prior cache (design 4): a PriorSource in front of another (usually the
// RemotePriorSource of the store service) that keeps recently used entries in memory, LRU by bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "core/base/mutex.h"
#include "core/priors/prior_source.h"
#include "store/room_priors.h"

namespace hl::store {

struct CacheOptions {
  // Bound on the cached entries' approximate memory (keys, values, bookkeeping). An entry larger
  // than the whole capacity is returned but not kept. [Units: bytes]
  size_t capacity_bytes = size_t{256} << 20;
  // Absent hyper-relations are not remembered by default: unlike every other kind, they appear
  // after the version is published (generation tasks write them), and a room that waited for one
  // must see it on its next attempt.
  bool cache_absent_hyper = false;
};

struct CacheCounters {
  uint64_t hits = 0;
  uint64_t misses = 0;
  uint64_t evictions = 0;
  size_t bytes = 0;    // current approximate size
  size_t entries = 0;  // current number of entries (absent markers included)
};

// Thread-safe. Entries are immutable per version: the cache key carries the base's version(), and
// a result fetched while the base changed version is returned but not kept. Absent results (OK
// nullptr) are cached like present ones (see cache_absent_hyper); errors are never cached. Two
// threads missing the same key at once both ask the base (no request coalescing); the lock is never
// held while the base is called.
class CachingPriorSource final : public priors::PriorSource {
 public:
  // `base` must outlive the cache.
  CachingPriorSource(const priors::PriorSource* base, CacheOptions options = {});

  uint64_t version() const override { return base_->version(); }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const override;
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override;
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const override;

  // Fills the cache from one batched fetch (RemotePriorSource::GetRoomPriors or FetchRoomPriors),
  // including the absent entries the bundle proves (pairs among its models without priors, models
  // without wall priors, unknown models). Ignored when bundle.version differs from version().
  void Insert(const RoomPriors& bundle);

  CacheCounters counters() const;

 private:
  enum class Kind : char {
    kModel = 'm',
    kSecondaries = 's',
    kPairwise = 'p',
    kChains = 'c',
    kHyper = 'h',
    kWall = 'w'
  };
  struct Entry {
    std::string key;
    std::shared_ptr<const void> value;  // nullptr: known absent
    size_t bytes = 0;
  };

  static std::string Key(Kind kind, uint64_t version, absl::string_view a,
                         absl::string_view b = {});

  // Returns true and sets *value on a hit (counted); counts a miss otherwise.
  bool Lookup(const std::string& key, std::shared_ptr<const void>* value) const;
  void Put(const std::string& key, std::shared_ptr<const void> value, size_t value_bytes) const;

  template <typename T, typename Fetch>
  absl::StatusOr<std::shared_ptr<const T>> GetOrFetch(const std::string& key, bool cache_absent,
                                                      Fetch fetch) const;

  const priors::PriorSource* const base_;
  const CacheOptions options_;

  mutable hl::base::Mutex mu_;
  // Most recently used first.
  mutable std::list<Entry> lru_ ABSL_GUARDED_BY(mu_);
  mutable absl::flat_hash_map<std::string, std::list<Entry>::iterator> index_ ABSL_GUARDED_BY(mu_);
  mutable CacheCounters counters_ ABSL_GUARDED_BY(mu_);
};

// Approximate heap footprint of one value, used for the cache's byte budget. [Units: bytes]
size_t ApproximateBytes(const scene::Model& model);
size_t ApproximateBytes(const std::vector<std::string>& ids);
size_t ApproximateBytes(const priors::PairwisePriors& pairwise);
size_t ApproximateBytes(const priors::PatternChains& chains);
size_t ApproximateBytes(const priors::HyperRelation& relation);
size_t ApproximateBytes(const priors::WallPriors& wall);

}  // namespace hl::store
