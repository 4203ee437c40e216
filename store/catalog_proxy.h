// The catalog reads of a standalone prior store, served by a coordinator that uses one
// (`coordinator --store-addr`): clients of the coordinator (`submit`'s previews and 3D scenes)
// read model categories and boxes where they send their rooms, as with an embedded store.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>

#include "hyperlayout/v1/store.grpc.pb.h"
#include "rpc/auth.h"
#include "rpc/status.h"

namespace hl::store {

// GetInfo and GetModel are forwarded to the store behind `channel` (the coordinator's own
// credentials), after the caller passes `auth` as for any read; the other methods stay
// UNIMPLEMENTED (priors are the workers' business: they read the store directly). Thread-safe.
class CatalogProxyService final : public hyperlayout::v1::PriorStoreService::Service {
 public:
  CatalogProxyService(const std::shared_ptr<grpc::Channel>& channel,
                      std::shared_ptr<const rpc::Authenticator> auth);

  grpc::Status GetInfo(grpc::ServerContext* context, const hyperlayout::v1::GetInfoRequest* request,
                       hyperlayout::v1::StoreInfo* out) override;
  grpc::Status GetModel(grpc::ServerContext* context,
                        const hyperlayout::v1::GetModelRequest* request,
                        hyperlayout::v1::GetModelResponse* out) override;

 private:
  // A client context for the forwarded call: the caller's deadline, at most 10 s.
  static std::unique_ptr<grpc::ClientContext> Forwarded(const grpc::ServerContext& context);

  const std::unique_ptr<hyperlayout::v1::PriorStoreService::Stub> stub_;
  const std::shared_ptr<const rpc::Authenticator> auth_;
};

}  // namespace hl::store
