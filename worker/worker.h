// The worker process (design 5): one bidirectional stream to the coordinator, tasks run on a TBB
// arena with one slot per core, credit-based flow control, a bounded prior cache, reconnection
// with backoff.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/base/mutex.h"
#include "core/priors/hyper_relation.h"
#include "hyperlayout/v1/worker.grpc.pb.h"
#include "rpc/transport.h"
#include "worker/prior_access.h"
#include "worker/task_runner.h"

namespace hl::worker {

struct WorkerOptions {
  std::string coordinator;  // host:port of the coordinator
  // TLS and token for the coordinator and the store (rpc/transport.h).
  rpc::TransportOptions transport;
  // Channels instead of an address (embedded mode: the coordinator's in-process channel). When
  // set, `coordinator` is only used in logs.
  std::function<std::shared_ptr<grpc::Channel>()> channel_factory;
  int slots = 0;                           // tasks run at once; 0: DetectCpuBudget (cpu_budget.h)
  int prefetch = -1;                       // tasks queued beyond the slots; <0: as many as slots
  std::string worker_id;                   // empty: "<host>-<pid>-<n>"
  size_t cache_bytes = size_t{256} << 20;  // prior cache bound. [bytes]
  absl::Duration backoff_initial = absl::Milliseconds(50);  // first reconnect delay
  absl::Duration backoff_max = absl::Seconds(2);            // reconnect delays double up to this
  int max_message_bytes = 64 << 20;                         // [bytes]
  priors::HyperOptions hyper;
  // Builds the prior access per connection; default: RemotePriorAccess(cache_bytes).
  PriorAccessFactory prior_access;
  // Called with true when the worker can take tasks (its stream to the coordinator is up and
  // the prior store answers) and with false when it no longer can; only on changes, in order,
  // from the worker's threads. Starts as false.
  std::function<void(bool serving)> on_health;
};

// Thread-safe. Runs until Stop().
class Worker {
 public:
  explicit Worker(WorkerOptions options);
  ~Worker();

  // Starts connecting in the background.
  void Start();
  // Disconnects and waits for running tasks to end. Idempotent.
  void Stop();
  // Runs in the calling thread until Stop() (from another thread or a signal handler thread).
  void Run();

  const std::string& id() const { return id_; }
  int64_t tasks_done() const { return tasks_done_.load(); }
  int64_t connections() const { return connections_.load(); }

 private:
  // One connection; returns when the stream ends.
  void ServeConnection();
  // Calls options_.on_health when `serving` differs from the last call's.
  void ReportHealth(bool serving);

  WorkerOptions options_;
  std::string id_;
  TaskRunner runner_;
  hl::base::Notification stop_;
  std::atomic<grpc::ClientContext*> context_{nullptr};
  hl::base::Mutex context_mu_;
  std::thread thread_;
  std::atomic<int64_t> tasks_done_{0};
  std::atomic<int64_t> connections_{0};
  hl::base::Mutex health_mu_;
  bool serving_ ABSL_GUARDED_BY(health_mu_) = false;
};

}  // namespace hl::worker
