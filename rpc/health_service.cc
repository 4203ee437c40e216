#include "rpc/health_service.h"

#include <grpcpp/ext/health_check_service_server_builder_option.h>

#include <memory>
#include <string>
#include <utility>

namespace hl::rpc {
namespace {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

// How often an open Watch looks whether its call was cancelled.
constexpr absl::Duration kWatchPoll = absl::Milliseconds(200);

// What the server's GetHealthCheckService() returns: the calls go to the service.
class Forward final : public grpc::HealthCheckServiceInterface {
 public:
  explicit Forward(HealthService* health) : health_(health) {}
  void SetServingStatus(const std::string& service, bool serving) override {
    health_->SetServingStatus(service, serving);
  }
  void SetServingStatus(bool serving) override { health_->SetServingStatus(serving); }
  void Shutdown() override { health_->Shutdown(); }

 private:
  HealthService* const health_;
};

}  // namespace

HealthService::HealthService() {
  hl::base::MutexLock lock(&mu_);
  serving_[""] = true;
}

void HealthService::SetServingStatus(const std::string& service, bool serving) {
  hl::base::MutexLock lock(&mu_);
  auto [it, added] = serving_.emplace(service, serving);
  if (!added && it->second == serving) return;
  it->second = serving;
  ++version_;
}

void HealthService::SetServingStatus(bool serving) {
  hl::base::MutexLock lock(&mu_);
  for (auto& [name, status] : serving_) status = serving;
  ++version_;
}

void HealthService::Shutdown() {
  hl::base::MutexLock lock(&mu_);
  shut_down_ = true;
  ++version_;
}

HealthService::Status HealthService::StatusOf(const std::string& service) const {
  const auto it = serving_.find(service);
  if (it == serving_.end()) return HealthCheckResponse::SERVICE_UNKNOWN;
  return it->second && !shut_down_ ? HealthCheckResponse::SERVING
                                   : HealthCheckResponse::NOT_SERVING;
}

namespace {

grpc::Status NameTooLong(const HealthCheckRequest& request) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                      "health: a service name is at most " +
                          std::to_string(HealthService::kMaxNameBytes) + " bytes, not " +
                          std::to_string(request.service().size()));
}

}  // namespace

grpc::Status HealthService::Check(grpc::ServerContext*, const HealthCheckRequest* request,
                                  HealthCheckResponse* response) {
  if (request->service().size() > kMaxNameBytes) return NameTooLong(*request);
  hl::base::MutexLock lock(&mu_);
  const Status status = StatusOf(request->service());
  if (status == HealthCheckResponse::SERVICE_UNKNOWN) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND,
                        "health: unknown service '" + request->service() + "'");
  }
  response->set_status(status);
  return grpc::Status::OK;
}

grpc::Status HealthService::Watch(grpc::ServerContext* context, const HealthCheckRequest* request,
                                  grpc::ServerWriter<HealthCheckResponse>* writer) {
  struct Seen {
    const uint64_t* version;
    uint64_t seen;
  };
  auto changed = [](Seen* s) { return *s->version != s->seen; };
  if (request->service().size() > kMaxNameBytes) return NameTooLong(*request);
  {
    hl::base::MutexLock lock(&mu_);
    if (watches_ >= kMaxWatches) {
      return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                          "health: " + std::to_string(kMaxWatches) +
                              " watches are open already; call Check instead");
    }
    ++watches_;
  }
  struct Closed {
    HealthService* self;
    ~Closed() {
      hl::base::MutexLock lock(&self->mu_);
      --self->watches_;
    }
  } closed{this};
  bool sent = false;
  Status last_sent = HealthCheckResponse::UNKNOWN;
  while (true) {
    Status status;
    bool last = false;
    uint64_t seen = 0;
    {
      hl::base::MutexLock lock(&mu_);
      seen = version_;
      status = StatusOf(request->service());
      last = shut_down_;
    }
    if (!sent || status != last_sent) {
      HealthCheckResponse response;
      response.set_status(status);
      if (!writer->Write(response)) return grpc::Status::CANCELLED;
      sent = true;
      last_sent = status;
    }
    if (last) return grpc::Status::OK;
    // Until a change, or the call's end (looked at every kWatchPoll).
    hl::base::MutexLock lock(&mu_);
    Seen args{&version_, seen};
    while (!mu_.AwaitWithTimeout(absl::Condition(+changed, &args), kWatchPoll)) {
      if (context->IsCancelled()) return grpc::Status::CANCELLED;
    }
  }
}

void ServeHealth(grpc::ServerBuilder& builder, HealthService* health) {
  builder.RegisterService(health);
  builder.SetOption(std::make_unique<grpc::HealthCheckServiceServerBuilderOption>(
      std::make_unique<Forward>(health)));
}

}  // namespace hl::rpc
