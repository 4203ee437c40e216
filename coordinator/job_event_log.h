// The events of one job as clients see them: durable events (room results, the summary) numbered
// 1, 2, ..., plus the latest live progress and stats snapshot. The journal holds the durable
// events; the log keeps a bounded tail of the newest in memory for live streams and reads older
// ones from the journal, so a job's memory does not grow with its rooms.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/base/mutex.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Thread-safe: the scheduler appends on its executor, stream handlers read and wait on theirs.
class JobEventLog {
 public:
  // Reads journalled events with sequence >= from, at most `max` (Journal::ReadEvents).
  using JournalReader =
      std::function<absl::StatusOr<std::vector<v1::JobEvent>>(uint64_t from, size_t max)>;
  static constexpr size_t kDefaultTail = 512;

  // `journal` unset: nothing is journalled and every event stays in memory (ephemeral jobs).
  explicit JobEventLog(JournalReader journal = nullptr, size_t tail = kDefaultTail);

  // Assigns the next sequence number to `event` and keeps it; the caller has journalled it (when
  // the log has a journal). After an event carrying a summary the log is closed (nothing else is
  // appended).
  uint64_t Append(v1::JobEvent event);
  // Append of each of `events` in order, under one lock: a waiting stream wakes once for them.
  void AppendAll(std::vector<v1::JobEvent> events);
  // Like Append, for an event the journal does not hold (a summary recovery computes): it stays
  // in memory for as long as the log lives.
  uint64_t AppendUnjournalled(v1::JobEvent event);
  // Recovery: events 1 .. last_sequence are in the journal; `closed` when they end with a summary.
  void ResumeAt(uint64_t last_sequence, bool closed);
  // The job finished: the journalled tail leaves memory (readers then read the journal).
  void ReleaseTail();
  void SetLive(const v1::Progress& progress, const v1::StatsSnapshot& stats);

  // Durable events with sequence >= from (at most `max`), in order. Events never change once
  // appended, so they are shared, not copied. An error is the journal's.
  absl::StatusOr<std::vector<std::shared_ptr<const v1::JobEvent>>> Read(uint64_t from,
                                                                        size_t max) const;
  uint64_t last_sequence() const;
  bool closed() const;
  // The live snapshot and its version (bumped by every SetLive).
  uint64_t Live(v1::Progress* progress, v1::StatsSnapshot* stats) const;
  // Events held in memory (tests).
  size_t events_in_memory() const;

  // Blocks until an event with sequence > after_sequence exists, the live snapshot is newer than
  // `after_live`, the log is closed, or `timeout` passes.
  void Wait(uint64_t after_sequence, uint64_t after_live, absl::Duration timeout) const;

 private:
  uint64_t Add(v1::JobEvent event, bool journalled) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const JournalReader journal_;
  const size_t tail_capacity_;
  mutable hl::base::Mutex mu_;
  // Events in order, in a deque that holds no memory while empty: libstdc++'s deque allocates
  // about 600 bytes even empty, and every finished job's log is kept (empty) until retention.
  class EventQueue {
   public:
    void push_back(std::shared_ptr<const v1::JobEvent> event) {
      if (events_ == nullptr) events_ = std::make_unique<Events>();
      events_->push_back(std::move(event));
    }
    void pop_front() {
      events_->pop_front();
      if (events_->empty()) events_.reset();
    }
    void clear() { events_.reset(); }
    bool empty() const { return events_ == nullptr; }
    size_t size() const { return events_ == nullptr ? 0 : events_->size(); }
    const std::shared_ptr<const v1::JobEvent>& operator[](size_t i) const { return (*events_)[i]; }

   private:
    using Events = std::deque<std::shared_ptr<const v1::JobEvent>>;
    std::unique_ptr<Events> events_;
  };
  // The newest events, tail_[i]->sequence() == first_in_tail_ + i; the events before it are in
  // the journal.
  EventQueue tail_ ABSL_GUARDED_BY(mu_);
  uint64_t first_in_tail_ ABSL_GUARDED_BY(mu_) = 1;
  // Events from this sequence on are not in the journal and never leave the tail.
  uint64_t unjournalled_from_ ABSL_GUARDED_BY(mu_) = UINT64_MAX;
  uint64_t last_sequence_ ABSL_GUARDED_BY(mu_) = 0;
  bool closed_ ABSL_GUARDED_BY(mu_) = false;
  v1::Progress progress_ ABSL_GUARDED_BY(mu_);
  v1::StatsSnapshot stats_ ABSL_GUARDED_BY(mu_);
  uint64_t live_version_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace hl::coordinator
