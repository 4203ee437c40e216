// A plaintext gRPC server that serves grpc.health.v1.Health and nothing else (no other service,
// no reflection), so that a prober that speaks plaintext only (the kubelet's native gRPC probe)
// can check a server whose own port requires TLS and tokens. It exposes only health status.
//
// Two service names answer:
//   ""          the process's status, set with SetServing (the main server's health: a
//               coordinator is NOT_SERVING while its journal cannot be written);
//   "liveness"  SERVING for as long as this server runs: a liveness probe on it restarts a process
//               that hangs or died, never one that is only not ready.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "rpc/health_service.h"

namespace hl::rpc {

// Thread-safe.
class HealthServer {
 public:
  static constexpr char kLivenessService[] = "liveness";

  // Serves on `listen` (host:port; port 0 lets the OS choose) with "" at `serving`.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<HealthServer>> Start(
      const std::string& listen, bool serving);
  ~HealthServer();
  HealthServer(const HealthServer&) = delete;
  HealthServer& operator=(const HealthServer&) = delete;

  // The bound TCP port.
  int port() const { return port_; }
  // Sets the status of "" (the process's status).
  void SetServing(bool serving);
  // Answers NOT_SERVING for every name, then stops serving. Idempotent.
  void Shutdown();

 private:
  HealthServer() = default;

  HealthService service_;  // outlives server_
  // Set once by Start.
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> shut_down_{false};
};

}  // namespace hl::rpc
