// The RocksDB prior store (design 4): one DB, one column family per prior kind (named
// PriorKind::kName: `models`, `pairwise`, `chains`, `hyper`, `wall`, and any other kind's on its
// first write) and `meta`; keys and values as in store/prior_kind.h and store/internal/keys.h.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "store/prior_store.h"

namespace hl::store {

struct RocksDbStoreOptions {
  // Opens without the DB lock (other processes may hold it, e.g. a running coordinator); every
  // write fails with FailedPrecondition. The served version is the one current at open time.
  bool read_only = false;
  bool create_if_missing = true;  // ignored when read_only
  // Refuses (FailedPrecondition, CheckPublished) a store that serves version 0: none of its
  // learning runs finished, so a reader sees no priors, and layouts from it would have none. For
  // the commands that lay out or serve from an existing store.
  bool require_published = false;
  // Shared LRU block cache of all column families. [Units: bytes]
  size_t block_cache_bytes = size_t{64} << 20;
  // Bloom filter bits per key (whole keys, and the dominant prefix in pair/hyper families).
  double bloom_bits_per_key = 10;
};

// Opens (creating when allowed) the store at directory `path`. Errors: the RocksDB status mapped to
// absl (IOError -> Unavailable, Corruption -> DataLoss, ...), naming `path`. The returned store is
// thread-safe; reads of a value that fails its checksum or does not parse return DataLoss naming
// the key.
[[nodiscard]] absl::StatusOr<std::unique_ptr<PriorStore>> OpenRocksDbStore(
    const std::string& path, const RocksDbStoreOptions& options = {});

// The column families every store has from its first open on.
inline constexpr const char* kColumnFamilies[] = {"models", "pairwise", "chains",
                                                  "hyper",  "wall",     "meta"};

}  // namespace hl::store
