#include "rpc/health_server.h"

#include <chrono>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "rpc/server_limits.h"

namespace hl::rpc {

absl::StatusOr<std::unique_ptr<HealthServer>> HealthServer::Start(const std::string& listen,
                                                                  bool serving) {
  std::unique_ptr<HealthServer> health(new HealthServer());
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &health->port_);
  ServeHealth(builder, &health->service_);
  // Probes are small and rare: a few threads, and messages of a few bytes.
  ServerLimits limits;
  limits.max_threads = 8;
  limits.max_message_bytes = 4096;
  limits.max_streams_per_connection = 8;
  ApplyServerLimits(builder, "health", limits);
  health->service_.SetServingStatus(kLivenessService, true);
  health->service_.SetServingStatus("", serving);
  health->server_ = builder.BuildAndStart();
  if (!health->server_ || health->port_ == 0) {
    return absl::UnavailableError(absl::StrCat("--health-listen '", listen, "': cannot listen"));
  }
  return health;
}

HealthServer::~HealthServer() { Shutdown(); }

void HealthServer::SetServing(bool serving) { service_.SetServingStatus("", serving); }

void HealthServer::Shutdown() {
  if (shut_down_.exchange(true)) return;
  // After this, SetServing changes nothing: the service answers NOT_SERVING to the end.
  service_.Shutdown();
  if (server_) {
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(200));
  }
}

}  // namespace hl::rpc
