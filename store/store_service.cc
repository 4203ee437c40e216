#include "store/store_service.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/base/status_macros.h"
#include "rpc/status.h"
#include "spdlog/spdlog.h"
#include "store/internal/keys.h"
#include "store/record_convert.h"

namespace hl::store {
namespace {

// Bound on the keys of one batched read.
constexpr int kMaxKeysPerRequest = 10000;

template <typename T>
absl::StatusOr<std::shared_ptr<const T>> Shared(absl::StatusOr<T> value) {
  if (!value.ok()) return value.status();
  return std::make_shared<const T>(std::move(value).value());
}

// A relation a peer wrote indexes the pairwise poses of its members under the version it is
// stored in: InvalidArgument naming the relation, the member and the index otherwise, so that a
// worker (a bug, or a forged one with a worker's certificate) cannot store a relation that fails
// every room that reads it. Store errors pass through.
absl::Status CheckPosesIndexed(const PriorStore& store, const priors::HyperRelation& relation) {
  const priors::HyperKey& key = relation.key;
  const std::string name = key.Encode();
  for (size_t m = 0; m < key.secondaries.size(); ++m) {
    HL_ASSIGN_OR_RETURN(std::shared_ptr<const priors::PairwisePriors> pairwise,
                        store.GetPairwise(key.dominant, key.secondaries[m]));
    if (pairwise == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("hyper-relation '", name, "': member '", key.secondaries[m],
                       "' has no pairwise priors with '", key.dominant, "'"));
    }
    for (size_t p = 0; p < relation.priors.size(); ++p) {
      const std::vector<uint32_t>& prior = relation.priors[p];
      if (m < prior.size() && prior[m] >= pairwise->poses.size()) {
        return absl::InvalidArgumentError(absl::StrCat(
            "hyper-relation '", name, "': priors[", p, "]: pose ", prior[m], " of member '",
            key.secondaries[m], "' is past its ", pairwise->poses.size(), " pairwise poses"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

hyperlayout::v1::RoomPriorsResponse ToProto(const RoomPriors& bundle) {
  hyperlayout::v1::RoomPriorsResponse out;
  out.set_version(bundle.version);
  for (const auto& m : bundle.models) *out.add_models() = ToRecord(*m);
  for (const auto& id : bundle.model_ids) {
    const bool found = std::any_of(bundle.models.begin(), bundle.models.end(),
                                   [&](const auto& m) { return m->id == id; });
    if (!found) out.add_missing_models(id);
  }
  for (const auto& [dominant, secondaries] : bundle.secondaries) {
    auto* list = out.add_secondaries();
    list->set_dominant(dominant);
    for (const auto& s : *secondaries) list->add_secondaries(s);
  }
  for (const auto& p : bundle.pairwise) *out.add_pairwise() = ToRecord(*p);
  for (const auto& c : bundle.chains) *out.add_chains() = ToRecord(*c);
  for (const auto& w : bundle.walls) *out.add_walls() = ToRecord(*w);
  for (const auto& h : bundle.hyper) *out.add_hyper() = ToRecord(*h);
  return out;
}

absl::StatusOr<RoomPriors> FromProto(const hyperlayout::v1::RoomPriorsResponse& message) {
  RoomPriors out;
  out.version = message.version();
  for (const auto& m : message.models()) {
    HL_ASSIGN_OR_RETURN(auto model, Shared(FromRecord(m)));
    out.model_ids.push_back(model->id);
    out.models.push_back(std::move(model));
  }
  out.model_ids.insert(out.model_ids.end(), message.missing_models().begin(),
                       message.missing_models().end());
  std::sort(out.model_ids.begin(), out.model_ids.end());
  for (const auto& list : message.secondaries()) {
    out.secondaries.emplace_back(list.dominant(),
                                 std::make_shared<const std::vector<std::string>>(
                                     list.secondaries().begin(), list.secondaries().end()));
  }
  for (const auto& p : message.pairwise()) {
    HL_ASSIGN_OR_RETURN(auto value, Shared(FromRecord(p)));
    out.pairwise.push_back(std::move(value));
  }
  for (const auto& c : message.chains()) {
    HL_ASSIGN_OR_RETURN(auto value, Shared(FromRecord(c)));
    out.chains.push_back(std::move(value));
  }
  for (const auto& w : message.walls()) {
    HL_ASSIGN_OR_RETURN(auto value, Shared(FromRecord(w)));
    out.walls.push_back(std::move(value));
  }
  for (const auto& h : message.hyper()) {
    HL_ASSIGN_OR_RETURN(auto value, Shared(FromRecord(h)));
    out.hyper.push_back(std::move(value));
  }
  return out;
}

absl::Status StoreServiceImpl::AdmitRead(grpc::ServerContext& context, uint64_t requested) const {
  if (auto p = auth_->Authorize(context, rpc::kAnyRole); !p.ok()) return p.status();
  const uint64_t served = store_->version();
  if (requested != 0 && requested != served) {
    return absl::FailedPreconditionError(
        absl::StrCat("prior version ", requested, " requested, the store serves ", served));
  }
  return absl::OkStatus();
}

grpc::Status StoreServiceImpl::GetInfo(grpc::ServerContext* context,
                                       const hyperlayout::v1::GetInfoRequest*,
                                       hyperlayout::v1::StoreInfo* out) {
  if (auto p = auth_->Authorize(*context, rpc::kAnyRole); !p.ok()) {
    return rpc::ToGrpcStatus(p.status());
  }
  absl::StatusOr<std::optional<hyperlayout::v1::StoreInfo>> counts = CountsForInfo();
  if (!counts.ok()) return rpc::ToGrpcStatus(counts.status());
  if (counts->has_value()) *out = **counts;
  // The version is read each time (a point read): it is what a client needs to read the rest.
  absl::StatusOr<StoreMeta> meta = store_->GetMeta();
  if (!meta.ok()) return rpc::ToGrpcStatus(meta.status());
  out->set_version(meta->version);
  out->set_learn_params(meta->learn_params);
  out->set_corpus_digest(meta->corpus_digest);
  return grpc::Status::OK;
}

absl::StatusOr<std::optional<hyperlayout::v1::StoreInfo>> StoreServiceImpl::CountsForInfo() {
  // A scan decodes every entry of the store: any caller may ask, and workers ask while they wait
  // for the store, so it is shared and rate-limited.
  {
    hl::base::MutexLock lock(&counts_mu_);
    const bool fresh = counts_.have && absl::Now() - counts_.at < kCountsMaxAge;
    if (fresh || counts_.scanning) {
      return counts_.have ? std::optional(counts_.info) : std::nullopt;
    }
    counts_.scanning = true;
  }
  absl::StatusOr<StoreStats> stats = store_->Stats();
  hl::base::MutexLock lock(&counts_mu_);
  counts_.scanning = false;
  if (absl::IsDataLoss(stats.status())) {
    // Damaged entries fail the rooms that need them (DATA_LOSS naming the key), not the store:
    // the version is served without counts (0), and the scan tried again after kCountsMaxAge.
    spdlog::error("store: GetInfo: {}; serving the version without counts",
                  std::string(stats.status().message()));
    counts_.have = true;
    counts_.at = absl::Now();
    counts_.info.Clear();
    return std::nullopt;
  }
  if (!stats.ok()) return stats.status();
  hyperlayout::v1::StoreInfo& info = counts_.info;
  info.Clear();
  info.set_models(stats->models);
  info.set_pairwise(stats->pairwise);
  info.set_chains(stats->chains);
  info.set_hyper(stats->hyper);
  info.set_wall(stats->wall);
  info.set_pairwise_samples(stats->pairwise_samples);
  counts_.have = true;
  counts_.at = absl::Now();
  return std::optional(info);
}

grpc::Status StoreServiceImpl::GetEntries(grpc::ServerContext* context,
                                          const hyperlayout::v1::GetEntriesRequest* request,
                                          hyperlayout::v1::GetEntriesResponse* out) {
  if (auto s = AdmitRead(*context, request->version()); !s.ok()) return rpc::ToGrpcStatus(s);
  if (request->keys_size() > kMaxKeysPerRequest) {
    return rpc::ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("GetEntries: more than ", kMaxKeysPerRequest, " keys")));
  }
  // Values go out as read (checksum checked, record bytes not re-encoded); the client decodes.
  const std::string prefix = internal::VersionPrefix(store_->version());
  for (const auto& key : request->keys()) {
    const std::string store_key = absl::StrCat(prefix, key);
    std::string value;
    absl::StatusOr<bool> found = store_->ReadRaw(request->kind(), store_key, &value);
    if (!found.ok()) return rpc::ToGrpcStatus(found.status());
    auto* entry = out->add_entries();
    if (!*found) continue;
    absl::StatusOr<absl::string_view> payload = internal::Payload(value, store_key);
    if (!payload.ok()) return rpc::ToGrpcStatus(payload.status());
    entry->set_found(true);
    entry->set_record(payload->data(), payload->size());
  }
  return grpc::Status::OK;
}

template <PriorKind Kind, typename Response>
grpc::Status StoreServiceImpl::GetOne(grpc::ServerContext* context, uint64_t version,
                                      const typename Kind::Key& key, Response* out,
                                      typename Kind::Record* (Response::*record)()) {
  if (auto s = AdmitRead(*context, version); !s.ok()) return rpc::ToGrpcStatus(s);
  auto value = store_->Get<Kind>(key);
  if (!value.ok()) return rpc::ToGrpcStatus(value.status());
  out->set_found(*value != nullptr);
  if (*value) *(out->*record)() = Kind::ToRecord(**value);
  return grpc::Status::OK;
}

grpc::Status StoreServiceImpl::GetModel(grpc::ServerContext* context,
                                        const hyperlayout::v1::GetModelRequest* request,
                                        hyperlayout::v1::GetModelResponse* out) {
  return GetOne<ModelKind>(context, request->version(), request->model_id(), out,
                           &hyperlayout::v1::GetModelResponse::mutable_model);
}

grpc::Status StoreServiceImpl::GetSecondaries(grpc::ServerContext* context,
                                              const hyperlayout::v1::GetSecondariesRequest* request,
                                              hyperlayout::v1::GetSecondariesResponse* out) {
  if (auto s = AdmitRead(*context, request->version()); !s.ok()) return rpc::ToGrpcStatus(s);
  auto list = store_->GetSecondaries(request->dominant());
  if (!list.ok()) return rpc::ToGrpcStatus(list.status());
  if (*list) {
    for (const auto& s : **list) out->add_secondaries(s);
  }
  return grpc::Status::OK;
}

grpc::Status StoreServiceImpl::GetPairwise(grpc::ServerContext* context,
                                           const hyperlayout::v1::GetPairRequest* request,
                                           hyperlayout::v1::GetPairwiseResponse* out) {
  return GetOne<PairwiseKind>(context, request->version(),
                              {request->dominant(), request->secondary()}, out,
                              &hyperlayout::v1::GetPairwiseResponse::mutable_pairwise);
}

grpc::Status StoreServiceImpl::GetChains(grpc::ServerContext* context,
                                         const hyperlayout::v1::GetPairRequest* request,
                                         hyperlayout::v1::GetChainsResponse* out) {
  return GetOne<ChainsKind>(context, request->version(),
                            {request->dominant(), request->secondary()}, out,
                            &hyperlayout::v1::GetChainsResponse::mutable_chains);
}

grpc::Status StoreServiceImpl::GetHyper(grpc::ServerContext* context,
                                        const hyperlayout::v1::GetHyperRequest* request,
                                        hyperlayout::v1::GetHyperResponse* out) {
  return GetOne<HyperKind>(context, request->version(), FromMessage(request->key()), out,
                           &hyperlayout::v1::GetHyperResponse::mutable_hyper);
}

grpc::Status StoreServiceImpl::GetWall(grpc::ServerContext* context,
                                       const hyperlayout::v1::GetWallRequest* request,
                                       hyperlayout::v1::GetWallResponse* out) {
  return GetOne<WallKind>(context, request->version(), request->model_id(), out,
                          &hyperlayout::v1::GetWallResponse::mutable_wall);
}

grpc::Status StoreServiceImpl::GetRoomPriors(grpc::ServerContext* context,
                                             const hyperlayout::v1::GetRoomPriorsRequest* request,
                                             hyperlayout::v1::RoomPriorsResponse* out) {
  if (auto s = AdmitRead(*context, request->version()); !s.ok()) return rpc::ToGrpcStatus(s);
  if (request->model_ids_size() > kMaxKeysPerRequest ||
      request->hyper_keys_size() > kMaxKeysPerRequest) {
    return rpc::ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("GetRoomPriors: more than ", kMaxKeysPerRequest, " model ids or hyper keys")));
  }
  std::vector<std::string> ids(request->model_ids().begin(), request->model_ids().end());
  std::vector<priors::HyperKey> keys;
  for (const auto& k : request->hyper_keys()) keys.push_back(FromMessage(k));
  auto bundle = FetchRoomPriors(*store_, ids, keys);
  if (!bundle.ok()) return rpc::ToGrpcStatus(bundle.status());
  *out = ToProto(*bundle);
  return grpc::Status::OK;
}

grpc::Status StoreServiceImpl::PutHyper(grpc::ServerContext* context,
                                        const hyperlayout::v1::PutHyperRequest* request,
                                        hyperlayout::v1::PutHyperResponse*) {
  if (auto p = auth_->Authorize(*context, rpc::kPriorWrites, /*needs_certificate=*/true); !p.ok()) {
    return rpc::ToGrpcStatus(p.status());
  }
  auto relation = FromRecord(request->hyper());
  if (!relation.ok()) return rpc::ToGrpcStatus(relation.status());
  absl::Status put = relation->prior_version == 0 || relation->prior_version == store_->version()
                         ? CheckPosesIndexed(*store_, *relation)
                         : absl::OkStatus();  // not stored (PriorStore::PutHyper)
  if (put.ok()) put = store_->PutHyper(*relation);
  if (IsInfrastructureError(put)) {
    // Said here, where the operator looks (at most every 10 s): the writers only retry.
    const int64_t now_ms = absl::ToUnixMillis(absl::Now());
    int64_t last = last_write_warning_ms_.load(std::memory_order_relaxed);
    if (now_ms - last >= 10'000 &&
        last_write_warning_ms_.compare_exchange_strong(last, now_ms, std::memory_order_relaxed)) {
      spdlog::warn(
          "store: a generated hyper-relation cannot be written, and is generated again "
          "until it can: {}",
          std::string(put.message()));
    }
  }
  return rpc::ToGrpcStatus(put);
}

}  // namespace hl::store
