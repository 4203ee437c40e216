#include "store/catalog_proxy.h"

#include <algorithm>
#include <chrono>

namespace hl::store {

CatalogProxyService::CatalogProxyService(const std::shared_ptr<grpc::Channel>& channel,
                                         std::shared_ptr<const rpc::Authenticator> auth)
    : stub_(hyperlayout::v1::PriorStoreService::NewStub(channel)), auth_(std::move(auth)) {}

std::unique_ptr<grpc::ClientContext> CatalogProxyService::Forwarded(
    const grpc::ServerContext& context) {
  auto forwarded = std::make_unique<grpc::ClientContext>();
  const auto limit = std::chrono::system_clock::now() + std::chrono::seconds(10);
  forwarded->set_deadline(std::min(context.deadline(), limit));
  return forwarded;
}

grpc::Status CatalogProxyService::GetInfo(grpc::ServerContext* context,
                                          const hyperlayout::v1::GetInfoRequest* request,
                                          hyperlayout::v1::StoreInfo* out) {
  if (auto p = auth_->Authorize(*context, rpc::kAnyRole); !p.ok()) {
    return rpc::ToGrpcStatus(p.status());
  }
  return stub_->GetInfo(Forwarded(*context).get(), *request, out);
}

grpc::Status CatalogProxyService::GetModel(grpc::ServerContext* context,
                                           const hyperlayout::v1::GetModelRequest* request,
                                           hyperlayout::v1::GetModelResponse* out) {
  if (auto p = auth_->Authorize(*context, rpc::kAnyRole); !p.ok()) {
    return rpc::ToGrpcStatus(p.status());
  }
  return stub_->GetModel(Forwarded(*context).get(), *request, out);
}

}  // namespace hl::store
