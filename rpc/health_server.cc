#include "rpc/health_server.h"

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
// EnableReflection turns on), so the health port serves health checking alone.
class WithoutPlugins final : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments* args) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    plugins->clear();
  }
};

}  // namespace

absl::StatusOr<std::unique_ptr<HealthServer>> HealthServer::Start(const std::string& listen,
                                                                  bool serving) {
  std::unique_ptr<HealthServer> health(new HealthServer());
  grpc::ServerBuilder builder;
  builder.AddListeningPort(listen, grpc::InsecureServerCredentials(), &health->port_);
  builder.SetOption(std::make_unique<WithoutPlugins>());
  ServeHealth(builder, &health->service_);
  // Probes are small and rare: a few threads, and messages of a few bytes.
  grpc::ResourceQuota quota("health");
  quota.SetMaxThreads(8);
  builder.SetResourceQuota(quota);
  builder.SetMaxReceiveMessageSize(4096);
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
