// grpc.health.v1.Health served on the synchronous API, in place of gRPC's default health
// service. The default one runs on the callback API, whose two threads in this gRPC version
// wake at every network event of the process: a coordinator streaming results spent a tenth of
// its CPU on them, for a service probes call once a second.
//
// Service names: "" is the server as a whole (SERVING when created); others are added by
// SetServingStatus. Check answers NOT_FOUND for a name never set; Watch answers SERVICE_UNKNOWN
// for one and stays open, sending each change.
//
// The service needs no credentials, so what a caller can make it hold is bounded: a name longer
// than kMaxNameBytes is INVALID_ARGUMENT, and each Watch holds a server thread, so at most
// kMaxWatches are open at once (RESOURCE_EXHAUSTED past them; probes call Check).
#pragma once

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <cstdint>
#include <map>
#include <string>

#include "absl/time/time.h"
#include "core/base/mutex.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace hl::rpc {

// Thread-safe.
class HealthService final : public grpc::health::v1::Health::Service {
 public:
  static constexpr size_t kMaxNameBytes = 256;
  static constexpr int kMaxWatches = 4;

  HealthService();

  void SetServingStatus(const std::string& service, bool serving);
  // Every name set so far, "" included.
  void SetServingStatus(bool serving);
  // NOT_SERVING for every name from now on, whatever is set later; open watches get it and end.
  void Shutdown();

  grpc::Status Check(grpc::ServerContext* context,
                     const grpc::health::v1::HealthCheckRequest* request,
                     grpc::health::v1::HealthCheckResponse* response) override;
  grpc::Status Watch(grpc::ServerContext* context,
                     const grpc::health::v1::HealthCheckRequest* request,
                     grpc::ServerWriter<grpc::health::v1::HealthCheckResponse>* writer) override;

 private:
  using Status = grpc::health::v1::HealthCheckResponse::ServingStatus;
  Status StatusOf(const std::string& service) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  mutable hl::base::Mutex mu_;
  std::map<std::string, bool> serving_ ABSL_GUARDED_BY(mu_);
  uint64_t version_ ABSL_GUARDED_BY(mu_) = 0;  // bumped by every change
  bool shut_down_ ABSL_GUARDED_BY(mu_) = false;
  int watches_ ABSL_GUARDED_BY(mu_) = 0;  // open Watch calls
};

// Serves `health` on the server `builder` builds, as that server's GetHealthCheckService()
// (so gRPC makes no default service for it). `health` must outlive the server.
void ServeHealth(grpc::ServerBuilder& builder, HealthService* health);

}  // namespace hl::rpc
