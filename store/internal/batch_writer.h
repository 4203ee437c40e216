// Accumulates entries for one version and writes them to a PriorStore in bounded batches.
// Confined to one thread.
#pragma once

#include <cstddef>

#include "absl/status/status.h"
#include "store/prior_store.h"

namespace hl::store::internal {

class BatchWriter {
 public:
  // Flushes once the batch holds `max_entries` entries or `max_poses` poses. [entries], [poses]
  BatchWriter(PriorStore& store, uint64_t version, size_t max_entries, size_t max_poses)
      : store_(store), max_entries_(max_entries), max_poses_(max_poses) {
    batch_.version = version;
  }

  // Add to batch(), then call Added with the entry's pose count.
  WriteBatch& batch() { return batch_; }
  [[nodiscard]] absl::Status Added(size_t poses) {
    poses_ += poses;
    if (batch_.size() >= max_entries_ || poses_ >= max_poses_) return Flush();
    return absl::OkStatus();
  }
  [[nodiscard]] absl::Status Flush() {
    if (batch_.size() == 0) return absl::OkStatus();
    absl::Status s = store_.Write(batch_);
    if (!s.ok()) return s;
    ++batches_;
    batch_.Clear();
    poses_ = 0;
    return absl::OkStatus();
  }
  size_t batches() const { return batches_; }

 private:
  PriorStore& store_;
  const size_t max_entries_;
  const size_t max_poses_;
  WriteBatch batch_;
  size_t poses_ = 0;
  size_t batches_ = 0;
};

}  // namespace hl::store::internal
