#include "coordinator/task_queue.h"

#include <algorithm>
#include <utility>

#include "core/base/map_util.h"

namespace hl::coordinator {

Task& TaskQueue::Add(TaskKind kind, std::string job_id, std::vector<int> units, bool front) {
  const uint64_t id = next_id_++;
  Task& task = tasks_[id];
  task.id = id;
  task.kind = kind;
  task.job_id = std::move(job_id);
  task.units = std::move(units);
  if (front) {
    ready_.push_front(id);
  } else {
    ready_.push_back(id);
  }
  return task;
}

Task* TaskQueue::Find(uint64_t id) { return base::FindOrNull(tasks_, id); }

const Task* TaskQueue::Find(uint64_t id) const { return base::FindOrNull(tasks_, id); }

void TaskQueue::Erase(uint64_t id) { tasks_.erase(id); }

Task* TaskQueue::PopReady() {
  const uint64_t id = ready_.front();
  ready_.pop_front();
  Task* task = Find(id);
  return task == nullptr || task->worker != 0 ? nullptr : task;
}

std::vector<uint64_t> TaskQueue::AddUnits(const std::string& job_id, const std::vector<int>& units,
                                          int shard_size, bool flush) {
  std::vector<int>& open = open_shards_[job_id];
  open.insert(open.end(), units.begin(), units.end());
  return FlushOpenShard(job_id, shard_size, flush);
}

std::vector<uint64_t> TaskQueue::FlushOpenShard(const std::string& job_id, int shard_size,
                                                bool all) {
  std::vector<uint64_t> added;
  auto it = open_shards_.find(job_id);
  if (it == open_shards_.end()) return added;
  std::vector<int>& open = it->second;
  const size_t shard = static_cast<size_t>(shard_size);
  size_t begin = 0;
  while (open.size() - begin >= shard || (all && begin < open.size())) {
    const size_t end = std::min(open.size(), begin + shard);
    std::vector<int> shard_units(open.begin() + static_cast<ptrdiff_t>(begin),
                                 open.begin() + static_cast<ptrdiff_t>(end));
    added.push_back(Add(TaskKind::kShard, job_id, std::move(shard_units), /*front=*/false).id);
    begin = end;
  }
  open.erase(open.begin(), open.begin() + static_cast<ptrdiff_t>(begin));
  if (open.empty()) open_shards_.erase(it);
  return added;
}

void TaskQueue::DropOpenShard(const std::string& job_id) { open_shards_.erase(job_id); }

size_t TaskQueue::open_units(const std::string& job_id) const {
  auto it = open_shards_.find(job_id);
  return it == open_shards_.end() ? 0 : it->second.size();
}

uint64_t TaskQueue::SplitAtJobEnd(uint64_t task_id, bool job_sealed, size_t workers) {
  // Re-assigned units (attempt > 1) keep their shards.
  Task* task = Find(task_id);
  if (task == nullptr || task->kind != TaskKind::kShard || task->units.size() < 2 ||
      task->attempt > 1) {
    return 0;
  }
  if (ready_.size() >= workers || !job_sealed) return 0;
  const size_t half = task->units.size() / 2;
  std::vector<int> rest(task->units.begin() + static_cast<ptrdiff_t>(half), task->units.end());
  task->units.resize(half);
  std::string job_id = task->job_id;  // Add may move `*task` (tasks_ rehashes)
  return Add(TaskKind::kShard, std::move(job_id), std::move(rest), /*front=*/true).id;
}

}  // namespace hl::coordinator
