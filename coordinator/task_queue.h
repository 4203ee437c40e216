// The scheduler's tasks (one of its managers, design 5): every live task by id, the ready queue
// dispatch takes them from, task numbering, and the shard policy: a job's units gather in its open
// shard, each full shard becomes a task, the rest at the job's seal, and a job's last shards are
// halved as they go out.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "coordinator/worker_registry.h"

namespace hl::coordinator {

struct EncodedRoom;

enum class TaskKind { kShard, kHyper, kNoop };
struct Task {
  uint64_t id = 0;
  TaskKind kind = TaskKind::kShard;
  std::string job_id;
  std::vector<int> units;
  // rooms[i] is the room of units[i], read from the journal when the task is dispatched.
  std::vector<std::shared_ptr<const EncodedRoom>> rooms;
  std::string hyper_key;  // HyperTaskRegistry::EntryKey
  int attempt = 1;        // which assignment this is
  WorkerId worker = 0;    // 0: queued
};

// Confined to its owner's thread (the scheduler's executor), like the scheduler. Task ids are
// 1, 2, ... in creation order, never reused.
class TaskQueue {
 public:
  // A new queued task, at the front of the ready queue or at its back. The reference is valid
  // until the next task is added.
  Task& Add(TaskKind kind, std::string job_id, std::vector<int> units, bool front);
  Task* Find(uint64_t id);
  const Task* Find(uint64_t id) const;
  // Forgets the task; its id may stay in the ready queue (PopReady skips it).
  void Erase(uint64_t id);

  // Takes the ready queue's first id: its task, or nullptr when that id is stale (its task is
  // gone or already assigned). Call only when !ready_empty().
  Task* PopReady();
  bool ready_empty() const { return ready_.empty(); }
  // Ids in the ready queue, stale ones included.
  size_t ready_size() const { return ready_.size(); }

  // Appends `units` of job `job_id` to its open shard; each full shard of `shard_size` units
  // (every unit when `flush`) becomes a shard task at the back of the ready queue. Returns the
  // new tasks' ids, in order.
  std::vector<uint64_t> AddUnits(const std::string& job_id, const std::vector<int>& units,
                                 int shard_size, bool flush);
  // The full shards of the job's open shard (all of it when `all`) become tasks, as AddUnits.
  std::vector<uint64_t> FlushOpenShard(const std::string& job_id, int shard_size, bool all);
  // The job's open shard is dropped (the job was cancelled or finished).
  void DropOpenShard(const std::string& job_id);
  // Units in the job's open shard.
  size_t open_units(const std::string& job_id) const;

  // A job's last shards spread over every worker instead of queueing behind one of them: while
  // fewer ids are ready than there are `workers`, a first-attempt shard task of two or more
  // units of a sealed job keeps its first half and its second half becomes a new task at the
  // front of the ready queue. Returns the new task's id, or 0 when `task_id` is not split.
  uint64_t SplitAtJobEnd(uint64_t task_id, bool job_sealed, size_t workers);

  size_t size() const { return tasks_.size(); }

 private:
  absl::flat_hash_map<uint64_t, Task> tasks_;
  std::deque<uint64_t> ready_;  // queued task ids (stale ids are skipped)
  absl::flat_hash_map<std::string, std::vector<int>> open_shards_;  // by job: units not in a task
  uint64_t next_id_ = 1;
};

}  // namespace hl::coordinator
