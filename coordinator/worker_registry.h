// The scheduler's workers (one of its managers, design 5): the connected workers in connection
// order, the round-robin choice of the next one with a credit, heartbeats and the silence after
// which a worker is dead, the leases of the tasks each holds, their cache counters and how many of
// their results were rejected.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/time/time.h"
#include "coordinator/clock.h"
#include "hyperlayout/v1/worker.pb.h"

namespace hl::coordinator {

// A worker connection as the scheduler sees it. Implementations are thread-safe and must not
// block (the scheduler calls them on its executor).
class WorkerLink {
 public:
  virtual ~WorkerLink() = default;
  virtual void Send(hyperlayout::v1::CoordinatorMessage message) = 0;
  // Ends the connection (the worker was declared dead).
  virtual void Close() = 0;
};

using WorkerId = uint64_t;

struct Worker {
  WorkerId id = 0;
  std::string name;
  int credits = 0;
  // The most tasks it may hold plus credits it has: its hello's slots + prefetch. Credits past
  // it (a worker that grants more than it declared) are dropped, so that one worker cannot take
  // every task of the queue and let their leases run out.
  int window = 0;
  absl::flat_hash_map<uint64_t, absl::Time> leases;  // task id -> its lease deadline
  absl::Time last_seen;
  hyperlayout::v1::CacheCounters cache;  // as of its last heartbeat
  std::shared_ptr<WorkerLink> link;
  int rejected = 0;  // its results that were not layouts of their rooms
};

struct WorkerRegistryOptions {
  absl::Duration lease = absl::Seconds(60);             // a task's lease from assignment
  absl::Duration heartbeat_timeout = absl::Seconds(3);  // silence after which a worker is dead
};

// Confined to its owner's thread (the scheduler's executor), like the scheduler. `clock` stamps
// when each worker was last heard from; it must outlive the registry.
class WorkerRegistry {
 public:
  static constexpr int kMaxCredits = 1 << 20;
  // Rejected results of one worker before it is disconnected.
  static constexpr int kMaxRejections = 3;

  WorkerRegistry(WorkerRegistryOptions options, const Clock* clock);

  // Worker `id` connected (seen now) with a `window` (clamped to [1, kMaxCredits]) and `credits`
  // (clamped to [0, window]); it comes last in the connection order. Pointers and references to
  // workers are valid until the next Connect or Disconnect.
  Worker& Connect(WorkerId id, std::string name, int window, int credits,
                  std::shared_ptr<WorkerLink> link);
  // Forgets worker `id` and logs its cache counters. Returns false for an unknown worker, else
  // the ids of the tasks it held, sorted, in `*held`.
  bool Disconnect(WorkerId id, std::vector<uint64_t>* held);
  Worker* Find(WorkerId id);
  const Worker* Find(WorkerId id) const;
  // Its name, "?" when unknown.
  std::string NameOf(WorkerId id) const;

  // The worker sent `credits` more (with the tasks it holds, capped at its window; never
  // overflows); it is seen now. False for an unknown worker.
  bool AddCredits(WorkerId id, int credits);
  // A heartbeat: the worker is seen now; its cache counters when the heartbeat has them.
  void Heartbeat(WorkerId id, const hyperlayout::v1::Heartbeat& heartbeat);
  // The worker was heard from (a result).
  void Seen(WorkerId id);
  // The workers, in connection order, silent for longer than the heartbeat timeout at `now`.
  std::vector<WorkerId> Silent(absl::Time now) const;

  // The next worker with a credit, round robin in connection order from the one after the last
  // chosen; nullptr when no worker has a credit.
  Worker* NextWithCredit();
  // `worker` takes task `task_id` for one credit, its lease ending options.lease after `now`.
  void Lease(Worker& worker, uint64_t task_id, absl::Time now);
  // Worker `id` no longer holds task `task_id` (finished, re-assigned or cancelled).
  void EndLease(WorkerId id, uint64_t task_id);
  // The tasks whose lease ended before `now`, sorted.
  std::vector<uint64_t> ExpiredLeases(absl::Time now) const;
  // Tasks held by worker `id`, -1 when unknown.
  int TasksHeldBy(WorkerId id) const;

  // `count` more results of worker `id` were rejected; true when it reached kMaxRejections.
  bool Rejected(WorkerId id, int count);

  // Sends `message` to worker `id` when it is connected.
  void Send(WorkerId id, hyperlayout::v1::CoordinatorMessage message);

  size_t size() const { return workers_.size(); }
  bool empty() const { return order_.empty(); }
  // Ids in the connection order (a worker that connected twice is in it twice).
  const std::vector<WorkerId>& order() const { return order_; }

 private:
  WorkerRegistryOptions options_;
  const Clock* clock_;
  absl::flat_hash_map<WorkerId, Worker> workers_;
  std::vector<WorkerId> order_;  // connection order: deterministic dispatch
  size_t next_ = 0;              // where the round robin goes on
};

}  // namespace hl::coordinator
