// The events of one job as clients see them: durable events (room results, the summary) numbered
// 1, 2, ... and kept for re-attachment, plus the latest live progress and stats snapshot.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/time/time.h"
#include "core/base/mutex.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Thread-safe: the scheduler appends on its executor, stream handlers read and wait on theirs.
class JobEventLog {
 public:
  // Assigns the next sequence number to `event` and keeps it. After an event carrying a summary
  // the log is closed (nothing else is appended).
  uint64_t Append(v1::JobEvent event);
  // Restores a journalled event with its original sequence number (recovery, in order).
  void Restore(v1::JobEvent event);
  void SetLive(const v1::Progress& progress, const v1::StatsSnapshot& stats);

  // Durable events with sequence >= from (at most `max`). Events never change once appended, so
  // they are shared, not copied.
  std::vector<std::shared_ptr<const v1::JobEvent>> Read(uint64_t from, size_t max) const;
  uint64_t last_sequence() const;
  bool closed() const;
  // The live snapshot and its version (bumped by every SetLive).
  uint64_t Live(v1::Progress* progress, v1::StatsSnapshot* stats) const;

  // Blocks until an event with sequence > after_sequence exists, the live snapshot is newer than
  // `after_live`, the log is closed, or `timeout` passes.
  void Wait(uint64_t after_sequence, uint64_t after_live, absl::Duration timeout) const;

 private:
  mutable hl::base::Mutex mu_;
  // events_[i]->sequence() == i + 1
  std::vector<std::shared_ptr<const v1::JobEvent>> events_ ABSL_GUARDED_BY(mu_);
  bool closed_ ABSL_GUARDED_BY(mu_) = false;
  v1::Progress progress_ ABSL_GUARDED_BY(mu_);
  v1::StatsSnapshot stats_ ABSL_GUARDED_BY(mu_);
  uint64_t live_version_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace hl::coordinator
