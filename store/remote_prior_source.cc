#include "core/base/status_macros.h"
#include "store/grpc_util.h"
#include "store/record_convert.h"
#include "store/store_service.h"

namespace hl::store {
namespace {

namespace v1 = ::hyperlayout::v1;

template <typename T>
absl::StatusOr<std::shared_ptr<const T>> SharedOrAbsent(bool found, absl::StatusOr<T> value) {
  if (!found) return std::shared_ptr<const T>();
  if (!value.ok()) return value.status();
  return std::make_shared<const T>(std::move(value).value());
}

}  // namespace

absl::StatusOr<std::unique_ptr<RemotePriorSource>> RemotePriorSource::Connect(
    std::shared_ptr<grpc::ChannelInterface> channel, RemoteOptions options) {
  auto stub = v1::PriorStoreService::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(context, options.timeout);
  v1::StoreInfo info;
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub->GetInfo(&context, v1::GetInfoRequest(), &info)));
  return std::unique_ptr<RemotePriorSource>(
      new RemotePriorSource(std::move(stub), options, info.version()));
}

absl::StatusOr<std::shared_ptr<const scene::Model>> RemotePriorSource::GetModel(
    absl::string_view model_id) const {
  v1::GetModelRequest request;
  request.set_version(version_);
  request.set_model_id(std::string(model_id));
  v1::GetModelResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetModel(&context, request, &response)));
  return SharedOrAbsent(response.found(), FromRecord(response.model()));
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> RemotePriorSource::GetSecondaries(
    absl::string_view dominant) const {
  v1::GetSecondariesRequest request;
  request.set_version(version_);
  request.set_dominant(std::string(dominant));
  v1::GetSecondariesResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetSecondaries(&context, request, &response)));
  return std::shared_ptr<const std::vector<std::string>>(
      std::make_shared<const std::vector<std::string>>(response.secondaries().begin(),
                                                       response.secondaries().end()));
}

absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> RemotePriorSource::GetPairwise(
    absl::string_view dominant, absl::string_view secondary) const {
  v1::GetPairRequest request;
  request.set_version(version_);
  request.set_dominant(std::string(dominant));
  request.set_secondary(std::string(secondary));
  v1::GetPairwiseResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetPairwise(&context, request, &response)));
  return SharedOrAbsent(response.found(), FromRecord(response.pairwise()));
}

absl::StatusOr<std::shared_ptr<const priors::PatternChains>> RemotePriorSource::GetChains(
    absl::string_view dominant, absl::string_view secondary) const {
  v1::GetPairRequest request;
  request.set_version(version_);
  request.set_dominant(std::string(dominant));
  request.set_secondary(std::string(secondary));
  v1::GetChainsResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetChains(&context, request, &response)));
  return SharedOrAbsent(response.found(), FromRecord(response.chains()));
}

absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> RemotePriorSource::GetHyper(
    const priors::HyperKey& key) const {
  v1::GetHyperRequest request;
  request.set_version(version_);
  *request.mutable_key() = ToMessage(key);
  v1::GetHyperResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetHyper(&context, request, &response)));
  return SharedOrAbsent(response.found(), FromRecord(response.hyper()));
}

absl::StatusOr<std::shared_ptr<const priors::WallPriors>> RemotePriorSource::GetWall(
    absl::string_view dominant) const {
  v1::GetWallRequest request;
  request.set_version(version_);
  request.set_model_id(std::string(dominant));
  v1::GetWallResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetWall(&context, request, &response)));
  return SharedOrAbsent(response.found(), FromRecord(response.wall()));
}

absl::StatusOr<RoomPriors> RemotePriorSource::GetRoomPriors(
    absl::Span<const std::string> model_ids, absl::Span<const priors::HyperKey> hyper_keys) const {
  v1::GetRoomPriorsRequest request;
  request.set_version(version_);
  for (const auto& id : model_ids) request.add_model_ids(id);
  for (const auto& key : hyper_keys) *request.add_hyper_keys() = ToMessage(key);
  v1::RoomPriorsResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetRoomPriors(&context, request, &response)));
  HL_ASSIGN_OR_RETURN(RoomPriors bundle, FromProto(response));
  for (const auto& key : hyper_keys) {
    bundle.hyper_keys.push_back(priors::HyperKey::Make(key.dominant, key.secondaries));
  }
  return bundle;
}

absl::Status RemotePriorSource::PutHyper(const priors::HyperRelation& relation) {
  v1::PutHyperRequest request;
  *request.mutable_hyper() = ToRecord(relation);
  if (relation.prior_version == 0) request.mutable_hyper()->set_prior_version(version_);
  v1::PutHyperResponse response;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  return FromGrpcStatus(stub_->PutHyper(&context, request, &response));
}

absl::StatusOr<RemoteStoreInfo> RemotePriorSource::GetInfo() const {
  v1::StoreInfo info;
  grpc::ClientContext context;
  SetDeadline(context, options_.timeout);
  HL_RETURN_IF_ERROR(FromGrpcStatus(stub_->GetInfo(&context, v1::GetInfoRequest(), &info)));
  RemoteStoreInfo out;
  out.meta = {info.version(), info.learn_params(), info.corpus_digest()};
  out.models = info.models();
  out.pairwise = info.pairwise();
  out.chains = info.chains();
  out.hyper = info.hyper();
  out.wall = info.wall();
  out.pairwise_samples = info.pairwise_samples();
  return out;
}

}  // namespace hl::store
