// The coordinator process (design 5): the scheduler on its serial executor, its journal, and one
// gRPC server with the client API, the worker protocol, health checking, reflection, and (hosted
// by default) the prior store service.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/clock.h"
#include "coordinator/journal.h"
#include "coordinator/scheduler.h"
#include "coordinator/serial_executor.h"
#include "coordinator/services.h"
#include "core/base/mutex.h"
#include "rpc/health_server.h"
#include "rpc/health_service.h"
#include "rpc/transport.h"

namespace hl::coordinator {

struct CoordinatorOptions {
  std::string listen = "127.0.0.1:0";  // host:port; port 0 lets the OS choose
  // host:port of a plaintext server with health checking only (rpc/health_server.h), reporting
  // the main server's status; empty: none.
  std::string health_listen;
  // Credentials and the check of calls (rpc/transport.h); unset: plaintext without tokens, which
  // only a loopback `listen` allows.
  std::optional<rpc::ServerTransport> transport;
  int max_threads = 1024;  // gRPC threads (streams and calls in flight); beyond: RESOURCE_EXHAUSTED
  std::string state_dir;   // the journal's RocksDB; empty: nothing survives a restart
  uint64_t prior_version = 0;  // the store's current version (hyper keys are per version)
  SchedulerOptions scheduler;
  ServiceOptions service;
  int max_message_bytes = 64 << 20;               // gRPC receive limit per message. [bytes]
  absl::Duration tick = absl::Milliseconds(100);  // lease and heartbeat checks
  // More services on the same server, not owned (e.g. the prior store service); each must outlive
  // the coordinator.
  std::vector<grpc::Service*> extra_services;
};

// Thread-safe.
class Coordinator {
 public:
  // Opens the journal and starts listening at once: health answers NOT_SERVING and every call is
  // refused with UNAVAILABLE while the journal's unfinished jobs are recovered on the executor;
  // then health turns SERVING. WaitRecovered() tells how the recovery ended.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<Coordinator>> Start(
      CoordinatorOptions options);
  ~Coordinator();

  // Blocks until the journal is recovered: OK, or why it could not be (a damaged journal: the
  // coordinator then serves nothing and should be shut down).
  [[nodiscard]] absl::Status WaitRecovered();
  // The bound TCP port (0 when listening on none).
  int port() const { return port_; }
  // The health server's bound port (0 without `health_listen`).
  int health_port() const { return health_ ? health_->port() : 0; }
  // A channel to this server that bypasses the network (embedded mode).
  std::shared_ptr<grpc::Channel> InProcessChannel();
  // Runs `fn` on the scheduler's executor and waits for it (tests, benchmarks).
  void WithScheduler(const std::function<void(Scheduler&)>& fn);
  // Stops serving (in-flight calls are cancelled) and the timers. Idempotent.
  void Shutdown();
  // Blocks until Shutdown() is called from another thread.
  void Wait();

 private:
  explicit Coordinator(CoordinatorOptions options);
  void TimerLoop();
  // Runs on the executor, first: Scheduler::Recover, then opens the services.
  void Recover();

  CoordinatorOptions options_;
  RealClock clock_;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<Scheduler> scheduler_;
  std::unique_ptr<SerialExecutor> executor_;
  std::unique_ptr<LayoutServiceImpl> layout_service_;
  std::unique_ptr<WorkerServiceImpl> worker_service_;
  rpc::HealthService health_service_;  // the main server's; outlives it
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> recovered_{false};
  absl::Status recovery_;  // written by Recover before recovery_done_ is notified
  hl::base::Notification recovery_done_;
  std::unique_ptr<rpc::HealthServer> health_;
  hl::base::Notification stop_;
  std::thread timer_;
};

// The SK-format JSON of a laid-out room (formats::WriteSkRoom over the room's sk_json).
absl::StatusOr<std::string> RenderSkRoom(const std::string& sk_json,
                                         const hyperlayout::v1::RoomLayout& layout);

}  // namespace hl::coordinator
