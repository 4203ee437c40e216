#include "rpc/health_server.h"

#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/impl/server_builder_option.h>
#include <grpcpp/impl/server_builder_plugin.h>
#include <grpcpp/resource_quota.h>

#include <chrono>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace hl::rpc {
namespace {

// Drops every plugin registered for all servers of the process (server reflection, which
// EnableHealthAndReflection turns on), so the health port serves health checking alone.
class WithoutPlugins final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments* args) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->clear();
  }
};

void Drain(grpc::ServerCompletionQueue* cq) {
  void* tag = nullptr;
  bool ok = false;
  while (cq->Next(&tag, &ok)) {
  }
}

}  // namespace

absl::StatusOr<std::unique_ptr<HealthServer>> HealthServer::Start(const std::string& listen,
                                                                  bool serving) {
  std::unique_ptr<HealthServer> health(new HealthServer());
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &health->port_);
  builder.SetOption(std::make_unique<WithoutPlugins>());
  // The health service uses the callback API, and a server with no synchronous service must
  // have a polled queue of its own; nothing else is ever queued on it.
  health->cq_ = builder.AddCompletionQueue(/*is_frequently_polled=*/true);
  // Probes are small and rare: a few threads, and messages of a few bytes.
  grpc::ResourceQuota quota("health");
  quota.SetMaxThreads(8);
  builder.SetResourceQuota(quota);
  builder.SetMaxReceiveMessageSize(4096);
  health->server_ = builder.BuildAndStart();
  if (!health->server_ || health->port_ == 0) {
    return absl::UnavailableError(absl::StrCat("--health-listen '", listen, "': cannot listen"));
  }
  health->poller_ = std::thread(Drain, health->cq_.get());
  grpc::HealthCheckServiceInterface* service = health->server_->GetHealthCheckService();
  if (service == nullptr) {
    return absl::InternalError("--health-listen: the server has no health checking service");
  }
  service->SetServingStatus(kLivenessService, true);
  service->SetServingStatus("", serving);
  return health;
}

HealthServer::~HealthServer() { Shutdown(); }

void HealthServer::SetServing(bool serving) {
  if (grpc::HealthCheckServiceInterface* service = server_->GetHealthCheckService()) {
    service->SetServingStatus("", serving);
  }
}

void HealthServer::Shutdown() {
  if (shut_down_.exchange(true)) return;
  if (server_) {
    // After this, SetServing changes nothing: the service answers NOT_SERVING to the end.
    if (grpc::HealthCheckServiceInterface* service = server_->GetHealthCheckService()) {
      service->Shutdown();
    }
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(200));
  }
  if (cq_) {
    cq_->Shutdown();
    if (poller_.joinable()) {
      poller_.join();
    } else {
      Drain(cq_.get());
    }
  }
}

}  // namespace hl::rpc
