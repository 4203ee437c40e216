#include "cli/embedded.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "worker/cpu_budget.h"

namespace hl::coordinator {

absl::StatusOr<std::unique_ptr<EmbeddedCluster>> EmbeddedCluster::Start(
    store::PriorStore* store, const EmbeddedOptions& options) {
  std::unique_ptr<EmbeddedCluster> cluster(new EmbeddedCluster());
  cluster->store_service_ = std::make_unique<store::StoreServiceImpl>(store);
  CoordinatorOptions coordinator;
  coordinator.listen = options.listen;
  coordinator.prior_version = store->version();
  coordinator.scheduler = options.scheduler;
  coordinator.extra_services.push_back(cluster->store_service_.get());
  absl::StatusOr<std::unique_ptr<Coordinator>> started = Coordinator::Start(std::move(coordinator));
  if (!started.ok()) return started.status();
  if (absl::Status recovered = (*started)->WaitRecovered(); !recovered.ok()) return recovered;
  cluster->coordinator_ = *std::move(started);
  const int n = options.workers > 0 ? options.workers : worker::DetectCpuBudget().cpus;
  Coordinator* raw = cluster->coordinator_.get();
  // One process, one prior cache: what one worker fetched, the others find.
  worker::PriorAccessFactory priors = worker::SharedRemotePriorAccess(options.cache_bytes);
  for (int i = 0; i < n; ++i) {
    worker::WorkerOptions w;
    w.coordinator = "in-process";
    w.channel_factory = [raw] { return raw->InProcessChannel(); };
    w.slots = options.slots_per_worker;
    w.prefetch = options.prefetch;
    w.worker_id = absl::StrCat("embedded-", i);
    w.prior_access = priors;
    cluster->workers_.push_back(std::make_unique<worker::Worker>(std::move(w)));
    cluster->workers_.back()->Start();
  }
  // Wait (briefly) until every worker has registered, so the first job starts on all of them.
  const absl::Time deadline = absl::Now() + absl::Seconds(5);
  while (absl::Now() < deadline) {
    size_t registered = 0;
    raw->WithScheduler([&](Scheduler& s) { registered = s.workers(); });
    if (static_cast<int>(registered) >= n) break;
    absl::SleepFor(absl::Milliseconds(2));
  }
  return cluster;
}

EmbeddedCluster::~EmbeddedCluster() {
  for (auto& w : workers_) w->Stop();
  workers_.clear();
  if (coordinator_) coordinator_->Shutdown();
}

}  // namespace hl::coordinator
