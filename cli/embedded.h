// Embedded mode (design 5): coordinator, prior store service and workers in one process, talking
// over in-process channels (grpc::Server::InProcessChannel), the same protocol as a real cluster.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/coordinator.h"
#include "store/prior_store.h"
#include "store/store_service.h"
#include "worker/worker.h"

namespace hl::coordinator {

struct EmbeddedOptions {
  int workers = 0;                         // 0: one per CPU it may use (worker/cpu_budget.h)
  int slots_per_worker = 1;                // tasks each worker runs at once
  int prefetch = 1;                        // tasks each worker queues beyond its slots
  size_t cache_bytes = size_t{256} << 20;  // the prior cache the workers share. [bytes]
  std::string listen;                      // also serve on TCP (empty: in-process only)
  SchedulerOptions scheduler;
};

// Thread-safe. Destruction stops the workers, then the coordinator.
class EmbeddedCluster {
 public:
  // `store` serves the priors and must outlive the cluster.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<EmbeddedCluster>> Start(
      store::PriorStore* store, const EmbeddedOptions& options);
  ~EmbeddedCluster();

  // A client channel to the coordinator (the client API and the store service).
  std::shared_ptr<grpc::Channel> channel() { return coordinator_->InProcessChannel(); }
  Coordinator& coordinator() { return *coordinator_; }
  int workers() const { return static_cast<int>(workers_.size()); }

 private:
  EmbeddedCluster() = default;

  std::unique_ptr<store::StoreServiceImpl> store_service_;
  std::unique_ptr<Coordinator> coordinator_;
  std::vector<std::unique_ptr<worker::Worker>> workers_;
};

}  // namespace hl::coordinator
