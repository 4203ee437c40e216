// Runs the coordinator's tasks (shards of rooms, hyper-relation generation, no-ops) on a TBB arena
// with one slot per core.
#pragma once

#include <tbb/task_arena.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

#include "absl/container/flat_hash_set.h"
#include "core/base/mutex.h"
#include "core/priors/hyper_relation.h"
#include "hyperlayout/v1/worker.pb.h"
#include "worker/prior_access.h"

namespace hl::worker {

namespace v1 = ::hyperlayout::v1;

// Runs one task to its result (in the calling thread). A shard unit whose room needs a missing
// hyper-relation reports its keys instead of a layout; bad rooms get per-unit errors. Thread-safe.
v1::TaskResult RunTask(const v1::Task& task, PriorAccess& priors,
                       const priors::HyperOptions& hyper);

// Thread-safe.
class TaskRunner {
 public:
  TaskRunner(int slots, priors::HyperOptions hyper);
  ~TaskRunner();  // waits for the tasks it runs

  int slots() const { return slots_; }
  // Queues `task`; `done` gets its result on an arena thread. A task cancelled before it starts
  // ends with a CANCELLED error and no units.
  void Submit(v1::Task task, std::shared_ptr<PriorAccess> priors,
              std::function<void(v1::TaskResult)> done);
  void Cancel(uint64_t task_id);
  // Blocks until every submitted task has called `done`.
  void Drain();
  int running() const { return running_.load(); }
  int pending() const { return pending_.load(); }

 private:
  const int slots_;
  const priors::HyperOptions hyper_;
  tbb::task_arena arena_;
  hl::base::Mutex mu_;
  absl::flat_hash_set<uint64_t> cancelled_ ABSL_GUARDED_BY(mu_);
  std::atomic<int> pending_{0};  // submitted, not done
  std::atomic<int> running_{0};
};

}  // namespace hl::worker
