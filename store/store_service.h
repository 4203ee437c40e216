// The prior store's gRPC service (proto/hyperlayout/v1/store.proto) and its client. The service is
// a thin adapter: convert the proto, call PriorStore, convert back, map absl::Status 1:1.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "absl/types/span.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "core/priors/prior_source.h"
#include "hyperlayout/v1/store.grpc.pb.h"
#include "rpc/auth.h"
#include "store/prior_kind.h"
#include "store/prior_store.h"
#include "store/room_priors.h"

namespace hl::store {

// Serves `store` (not owned, must outlive the service). Thread-safe: gRPC calls it from many
// threads and PriorStore is thread-safe. A request whose version is neither 0 nor the store's
// current version fails with FAILED_PRECONDITION. Calls are checked by `auth`: reads are open to
// every role, PutHyper to workers and admin only (with a verified client certificate when the
// server has a client CA).
class StoreServiceImpl final : public hyperlayout::v1::PriorStoreService::Service {
 public:
  explicit StoreServiceImpl(PriorStore* store, std::shared_ptr<const rpc::Authenticator> auth =
                                                   rpc::Authenticator::Open())
      : store_(store), auth_(std::move(auth)) {}

  grpc::Status GetInfo(grpc::ServerContext*, const hyperlayout::v1::GetInfoRequest*,
                       hyperlayout::v1::StoreInfo*) override;
  grpc::Status GetEntries(grpc::ServerContext*, const hyperlayout::v1::GetEntriesRequest*,
                          hyperlayout::v1::GetEntriesResponse*) override;
  // The per-kind reads of clients that predate GetEntries.
  grpc::Status GetModel(grpc::ServerContext*, const hyperlayout::v1::GetModelRequest*,
                        hyperlayout::v1::GetModelResponse*) override;
  grpc::Status GetSecondaries(grpc::ServerContext*, const hyperlayout::v1::GetSecondariesRequest*,
                              hyperlayout::v1::GetSecondariesResponse*) override;
  grpc::Status GetPairwise(grpc::ServerContext*, const hyperlayout::v1::GetPairRequest*,
                           hyperlayout::v1::GetPairwiseResponse*) override;
  grpc::Status GetChains(grpc::ServerContext*, const hyperlayout::v1::GetPairRequest*,
                         hyperlayout::v1::GetChainsResponse*) override;
  grpc::Status GetHyper(grpc::ServerContext*, const hyperlayout::v1::GetHyperRequest*,
                        hyperlayout::v1::GetHyperResponse*) override;
  grpc::Status GetWall(grpc::ServerContext*, const hyperlayout::v1::GetWallRequest*,
                       hyperlayout::v1::GetWallResponse*) override;
  grpc::Status GetRoomPriors(grpc::ServerContext*, const hyperlayout::v1::GetRoomPriorsRequest*,
                             hyperlayout::v1::RoomPriorsResponse*) override;
  grpc::Status PutHyper(grpc::ServerContext*, const hyperlayout::v1::PutHyperRequest*,
                        hyperlayout::v1::PutHyperResponse*) override;

 private:
  // Authorizes a read and checks its version.
  absl::Status AdmitRead(grpc::ServerContext& context, uint64_t requested) const;
  // One entry of `Kind` as a legacy per-kind response.
  template <PriorKind Kind, typename Response>
  grpc::Status GetOne(grpc::ServerContext* context, uint64_t version, const typename Kind::Key& key,
                      Response* out, typename Kind::Record* (Response::*record)());

  // The entry counts of GetInfo: `info` with its counts set, from a scan of the whole store at
  // most every kCountsMaxAge; one scan at a time (callers meanwhile get the last counts).
  static constexpr absl::Duration kCountsMaxAge = absl::Seconds(30);
  struct Counts {
    bool have = false;
    bool scanning = false;
    absl::Time at;
    hyperlayout::v1::StoreInfo info;
  };
  // The last counts, after a scan if they are older than kCountsMaxAge and none is running;
  // nullopt while the first scan runs, or when it failed with DATA_LOSS.
  absl::StatusOr<std::optional<hyperlayout::v1::StoreInfo>> CountsForInfo();

  PriorStore* const store_;
  const std::shared_ptr<const rpc::Authenticator> auth_;
  hl::base::Mutex counts_mu_;
  Counts counts_ ABSL_GUARDED_BY(counts_mu_);
  std::atomic<int64_t> last_write_warning_ms_{0};  // PutHyper's refusals, logged every 10 s
};

struct RemoteOptions {
  absl::Duration timeout = absl::Seconds(10);  // per call deadline
  // Infrastructure errors (UNAVAILABLE, DEADLINE_EXCEEDED, ABORTED: the store restarting, stopped
  // or overloaded) are retried with exponential backoff and full jitter, from backoff_initial up to
  // backoff_max, until retry_budget has passed since the first try; then the last error returns.
  // (A worker's prefetch and one lookup stay within a task's lease, 60 s by default.)
  absl::Duration retry_budget = absl::Seconds(20);
  absl::Duration backoff_initial = absl::Milliseconds(50);
  absl::Duration backoff_max = absl::Seconds(2);
};

// Whether `status` is an infrastructure error (the store or a peer unreachable, overloaded or
// too slow) rather than a verdict on the request: UNAVAILABLE, DEADLINE_EXCEEDED, ABORTED.
bool IsInfrastructureError(const absl::Status& status);

// What GetInfo reports.
struct RemoteStoreInfo {
  StoreMeta meta;
  uint64_t models = 0, pairwise = 0, chains = 0, hyper = 0, wall = 0, pairwise_samples = 0;
};

// A PriorSource (and PriorSink for generated hyper-relations) over a PriorStoreService channel.
// Pinned to the version the server served at Connect: if the server moves to another version,
// calls fail with FailedPrecondition rather than mixing versions. Thread-safe; no caching (put a
// CachingPriorSource in front).
class RemotePriorSource final : public PriorSourceByKind<RemotePriorSource>,
                                public priors::PriorSink {
 public:
  // Asks the server for its version (GetInfo). Errors: the RPC's status.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<RemotePriorSource>> Connect(
      const std::shared_ptr<grpc::ChannelInterface>& channel, RemoteOptions options = {});

  uint64_t version() const override { return version_; }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;

  // The entry of any kind under `key` (one GetEntries call); OK nullptr when absent.
  template <PriorKind Kind>
  [[nodiscard]] absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(
      const typename Kind::Key& key) const {
    const std::string store_key = StoreKey<Kind>(version_, key);
    HL_ASSIGN_OR_RETURN(std::optional<std::string> record,
                        GetRecord(Kind::kName, absl::string_view(store_key).substr(8)));
    if (!record) return std::shared_ptr<const typename Kind::Value>();
    return DecodeRecord<Kind>(*record, store_key);
  }

  // The fast path: one RPC for everything a room needs (see RoomPriors).
  [[nodiscard]] absl::StatusOr<RoomPriors> GetRoomPriors(
      absl::Span<const std::string> model_ids,
      absl::Span<const priors::HyperKey> hyper_keys = {}) const;

  // prior_version 0 is sent as this source's version.
  [[nodiscard]] absl::Status PutHyper(const priors::HyperRelation& relation) override;

  [[nodiscard]] absl::StatusOr<RemoteStoreInfo> GetInfo() const;
  // One GetInfo try with a deadline of `timeout`, no retries: whether the store answers now.
  [[nodiscard]] absl::Status Ping(absl::Duration timeout) const;

 private:
  // The serialised record of `kind` under `key` (encoded, no version prefix); nullopt: absent.
  absl::StatusOr<std::optional<std::string>> GetRecord(absl::string_view kind,
                                                       absl::string_view key) const;

  RemotePriorSource(std::unique_ptr<hyperlayout::v1::PriorStoreService::Stub> stub,
                    RemoteOptions options, uint64_t version)
      : stub_(std::move(stub)), options_(options), version_(version) {}

  std::unique_ptr<hyperlayout::v1::PriorStoreService::Stub> stub_;
  const RemoteOptions options_;
  const uint64_t version_;
};

// Bundle <-> message, shared by the service and the client.
hyperlayout::v1::RoomPriorsResponse ToProto(const RoomPriors& bundle);
[[nodiscard]] absl::StatusOr<RoomPriors> FromProto(
    const hyperlayout::v1::RoomPriorsResponse& message);

}  // namespace hl::store
