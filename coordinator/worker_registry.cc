#include "coordinator/worker_registry.h"

#include <algorithm>
#include <utility>

#include "core/base/map_util.h"
#include "spdlog/spdlog.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

WorkerRegistry::WorkerRegistry(WorkerRegistryOptions options, const Clock* clock)
    : options_(options), clock_(clock) {}

Worker& WorkerRegistry::Connect(WorkerId id, std::string name, int window, int credits,
                                std::shared_ptr<WorkerLink> link) {
  Worker& w = workers_[id];
  w.id = id;
  w.name = std::move(name);
  w.window = std::clamp(window, 1, kMaxCredits);
  w.credits = std::clamp(credits, 0, w.window);
  w.last_seen = clock_->Now();
  w.link = std::move(link);
  order_.push_back(id);
  return w;
}

bool WorkerRegistry::Disconnect(WorkerId id, std::vector<uint64_t>* held) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return false;
  const v1::CacheCounters& cache = it->second.cache;
  const int64_t lookups = cache.hits() + cache.misses();
  spdlog::info(
      "coordinator: worker {} left; its prior cache: {} hits, {} misses ({:.1f}% hits), {} bytes",
      it->second.name, cache.hits(), cache.misses(),
      lookups > 0 ? 100.0 * static_cast<double>(cache.hits()) / static_cast<double>(lookups) : 0.0,
      cache.bytes());
  held->clear();
  for (const auto& [task_id, deadline] : it->second.leases) held->push_back(task_id);
  std::sort(held->begin(), held->end());
  workers_.erase(it);
  order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
  return true;
}

Worker* WorkerRegistry::Find(WorkerId id) { return base::FindOrNull(workers_, id); }

const Worker* WorkerRegistry::Find(WorkerId id) const { return base::FindOrNull(workers_, id); }

std::string WorkerRegistry::NameOf(WorkerId id) const {
  const Worker* w = Find(id);
  return w == nullptr ? "?" : w->name;
}

bool WorkerRegistry::AddCredits(WorkerId id, int credits) {
  Worker* w = Find(id);
  if (w == nullptr) return false;
  const int64_t room = std::max<int64_t>(0, w->window - static_cast<int64_t>(w->leases.size()));
  w->credits = static_cast<int>(std::min(room, int64_t{w->credits} + std::max(0, credits)));
  w->last_seen = clock_->Now();
  return true;
}

void WorkerRegistry::Heartbeat(WorkerId id, const v1::Heartbeat& heartbeat) {
  Worker* w = Find(id);
  if (w == nullptr) return;
  w->last_seen = clock_->Now();
  if (heartbeat.has_cache()) w->cache = heartbeat.cache();
}

void WorkerRegistry::Seen(WorkerId id) {
  if (Worker* w = Find(id)) w->last_seen = clock_->Now();
}

std::vector<WorkerId> WorkerRegistry::Silent(absl::Time now) const {
  std::vector<WorkerId> silent;
  for (WorkerId id : order_) {
    const Worker* w = Find(id);
    if (w != nullptr && now - w->last_seen > options_.heartbeat_timeout) silent.push_back(id);
  }
  return silent;
}

Worker* WorkerRegistry::NextWithCredit() {
  for (size_t i = 0; i < order_.size(); ++i) {
    const size_t k = (next_ + i) % order_.size();
    Worker* w = Find(order_[k]);
    if (w != nullptr && w->credits > 0) {
      next_ = k + 1;
      return w;
    }
  }
  return nullptr;
}

void WorkerRegistry::Lease(Worker& worker, uint64_t task_id, absl::Time now) {
  worker.leases[task_id] = now + options_.lease;
  --worker.credits;
}

void WorkerRegistry::EndLease(WorkerId id, uint64_t task_id) {
  if (Worker* w = Find(id)) w->leases.erase(task_id);
}

std::vector<uint64_t> WorkerRegistry::ExpiredLeases(absl::Time now) const {
  std::vector<uint64_t> expired;
  for (const auto& [id, worker] : workers_) {
    for (const auto& [task_id, deadline] : worker.leases) {
      if (deadline < now) expired.push_back(task_id);
    }
  }
  std::sort(expired.begin(), expired.end());
  return expired;
}

int WorkerRegistry::TasksHeldBy(WorkerId id) const {
  const Worker* w = Find(id);
  return w == nullptr ? -1 : static_cast<int>(w->leases.size());
}

bool WorkerRegistry::Rejected(WorkerId id, int count) {
  Worker* w = Find(id);
  if (w == nullptr) return false;
  w->rejected += count;
  return w->rejected >= kMaxRejections;
}

void WorkerRegistry::Send(WorkerId id, v1::CoordinatorMessage message) {
  if (Worker* w = Find(id)) w->link->Send(std::move(message));
}

}  // namespace hl::coordinator
