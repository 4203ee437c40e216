#include <algorithm>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/base/status_macros.h"
#include "rpc/status.h"
#include "store/record_convert.h"
#include "store/store_service.h"

namespace hl::store {
namespace {

namespace v1 = ::hyperlayout::v1;

// Runs `call` with a fresh context and the per-call deadline; retries infrastructure errors with
// exponential backoff and full jitter until options.retry_budget has passed.
template <typename Call>
absl::Status RetryCall(const RemoteOptions& options, const char* what, Call&& call) {
  const absl::Time start = absl::Now();
  absl::Duration backoff = options.backoff_initial;
  thread_local std::minstd_rand random(std::random_device{}());
  for (int tries = 1;; ++tries) {
    grpc::ClientContext context;
    rpc::SetDeadline(context, options.timeout);
    absl::Status status = rpc::FromGrpcStatus(call(&context));
    if (status.ok() || !IsInfrastructureError(status)) return status;
    const absl::Duration elapsed = absl::Now() - start;
    if (elapsed + backoff > options.retry_budget) {
      return absl::Status(status.code(),
                          absl::StrCat("prior store ", what, ": ", status.message(), " (", tries,
                                       " tries over ", absl::FormatDuration(elapsed), ")"));
    }
    std::uniform_real_distribution<double> jitter(0.0, 1.0);
    absl::SleepFor(backoff * jitter(random));
    backoff = std::min(backoff * 2, options.backoff_max);
  }
}

}  // namespace

bool IsInfrastructureError(const absl::Status& status) {
  return absl::IsUnavailable(status) || absl::IsDeadlineExceeded(status) || absl::IsAborted(status);
}

absl::StatusOr<std::unique_ptr<RemotePriorSource>> RemotePriorSource::Connect(
    const std::shared_ptr<grpc::ChannelInterface>& channel, RemoteOptions options) {
  auto stub = v1::PriorStoreService::NewStub(channel);
  v1::StoreInfo info;
  HL_RETURN_IF_ERROR(RetryCall(options, "GetInfo", [&](grpc::ClientContext* context) {
    return stub->GetInfo(context, v1::GetInfoRequest(), &info);
  }));
  return std::unique_ptr<RemotePriorSource>(
      new RemotePriorSource(std::move(stub), options, info.version()));
}

absl::StatusOr<std::optional<std::string>> RemotePriorSource::GetRecord(
    absl::string_view kind, absl::string_view key) const {
  v1::GetEntriesRequest request;
  request.set_version(version_);
  request.set_kind(std::string(kind));
  request.add_keys(std::string(key));
  v1::GetEntriesResponse response;
  HL_RETURN_IF_ERROR(RetryCall(options_, "GetEntries", [&](grpc::ClientContext* context) {
    return stub_->GetEntries(context, request, &response);
  }));
  if (response.entries_size() != 1) {
    return absl::InternalError(
        absl::StrCat("prior store GetEntries: ", response.entries_size(), " entries for 1 key"));
  }
  v1::Entry* entry = response.mutable_entries(0);
  if (!entry->found()) return std::nullopt;
  return std::move(*entry->mutable_record());
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> RemotePriorSource::GetSecondaries(
    absl::string_view dominant) const {
  v1::GetSecondariesRequest request;
  request.set_version(version_);
  request.set_dominant(std::string(dominant));
  v1::GetSecondariesResponse response;
  HL_RETURN_IF_ERROR(RetryCall(options_, "GetSecondaries", [&](grpc::ClientContext* context) {
    return stub_->GetSecondaries(context, request, &response);
  }));
  return std::shared_ptr<const std::vector<std::string>>(
      std::make_shared<const std::vector<std::string>>(response.secondaries().begin(),
                                                       response.secondaries().end()));
}

absl::StatusOr<RoomPriors> RemotePriorSource::GetRoomPriors(
    absl::Span<const std::string> model_ids, absl::Span<const priors::HyperKey> hyper_keys) const {
  v1::GetRoomPriorsRequest request;
  request.set_version(version_);
  for (const auto& id : model_ids) request.add_model_ids(id);
  for (const auto& key : hyper_keys) *request.add_hyper_keys() = ToMessage(key);
  v1::RoomPriorsResponse response;
  HL_RETURN_IF_ERROR(RetryCall(options_, "GetRoomPriors", [&](grpc::ClientContext* context) {
    return stub_->GetRoomPriors(context, request, &response);
  }));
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
  return RetryCall(options_, "PutHyper", [&](grpc::ClientContext* context) {
    return stub_->PutHyper(context, request, &response);
  });
}

absl::Status RemotePriorSource::Ping(absl::Duration timeout) const {
  v1::StoreInfo info;
  grpc::ClientContext context;
  rpc::SetDeadline(context, timeout);
  return rpc::FromGrpcStatus(stub_->GetInfo(&context, v1::GetInfoRequest(), &info));
}

absl::StatusOr<RemoteStoreInfo> RemotePriorSource::GetInfo() const {
  v1::StoreInfo info;
  HL_RETURN_IF_ERROR(RetryCall(options_, "GetInfo", [&](grpc::ClientContext* context) {
    return stub_->GetInfo(context, v1::GetInfoRequest(), &info);
  }));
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
