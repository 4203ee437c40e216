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
#include "store/prior_kind.h"
#include "store/room_priors.h"

namespace hl::store {

// Approximate heap footprint of one value, used for the cache's byte budget. [Units: bytes]
size_t ApproximateBytes(const scene::Model& model);
size_t ApproximateBytes(const std::vector<std::string>& ids);
size_t ApproximateBytes(const priors::PairwisePriors& pairwise);
size_t ApproximateBytes(const priors::PatternChains& chains);
size_t ApproximateBytes(const priors::HyperRelation& relation);
size_t ApproximateBytes(const priors::WallPriors& wall);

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
class CachingPriorSource final : public PriorSourceByKind<CachingPriorSource> {
 public:
  // `base` must outlive the cache.
  CachingPriorSource(const priors::PriorSource* base, CacheOptions options = {});

  uint64_t version() const override { return base_->version(); }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;

  // Every kind the core reads (see ReadFromSource), cached under (kind, version, key).
  template <PriorKind Kind>
  absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(
      const typename Kind::Key& key) const {
    const bool cache_absent = AbsentMayAppear<Kind>() ? options_.cache_absent_hyper : true;
    return GetOrFetch<typename Kind::Value>(EntryKey<Kind>(version(), key), cache_absent,
                                            [&] { return ReadFromSource<Kind>(*base_, key); });
  }

  // Fills the cache from one batched fetch (RemotePriorSource::GetRoomPriors or FetchRoomPriors),
  // including the absent entries the bundle proves (pairs among its models without priors, models
  // without wall priors, unknown models). Ignored when bundle.version differs from version().
  void Insert(const RoomPriors& bundle);

  CacheCounters counters() const;

 private:
  struct Entry {
    std::string key;
    std::shared_ptr<const void> value;  // nullptr: known absent
    size_t bytes = 0;
  };

  // The kind's name, '\0', the version (8 bytes) and the encoded key.
  static std::string EntryKey(absl::string_view kind, uint64_t version, absl::string_view key);
  template <PriorKind Kind>
  static std::string EntryKey(uint64_t version, const typename Kind::Key& key) {
    return EntryKey(Kind::kName, version, Kind::EncodeKey(key));
  }

  // Returns true and sets *value on a hit (counted); counts a miss otherwise.
  bool Lookup(const std::string& key, std::shared_ptr<const void>* value) const;
  void Put(const std::string& key, std::shared_ptr<const void> value, size_t value_bytes) const;

  template <typename T, typename Fetch>
  absl::StatusOr<std::shared_ptr<const T>> GetOrFetch(const std::string& key, bool cache_absent,
                                                      Fetch fetch) const {
    std::shared_ptr<const void> cached;
    if (Lookup(key, &cached)) return std::static_pointer_cast<const T>(cached);
    const uint64_t version_before = base_->version();
    absl::StatusOr<std::shared_ptr<const T>> fetched = fetch();
    if (!fetched.ok()) return fetched;
    // The key was built with the version read before the fetch; keep the result only if the
    // base did not move on meanwhile.
    if (base_->version() != version_before) return fetched;
    if (*fetched) {
      Put(key, *fetched, ApproximateBytes(**fetched));
    } else if (cache_absent) {
      Put(key, nullptr, 0);
    }
    return fetched;
  }

  const priors::PriorSource* const base_;
  const CacheOptions options_;

  mutable hl::base::Mutex mu_;
  // Most recently used first.
  mutable std::list<Entry> lru_ ABSL_GUARDED_BY(mu_);
  mutable absl::flat_hash_map<std::string, std::list<Entry>::iterator> index_ ABSL_GUARDED_BY(mu_);
  mutable CacheCounters counters_ ABSL_GUARDED_BY(mu_);
};

}  // namespace hl::store
