// How a worker reaches the priors: a read side for the engine (behind a bounded cache) and the
// write side for generated hyper-relations.
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <memory>

#include "absl/status/statusor.h"
#include "core/priors/prior_source.h"
#include "core/scene/scene.h"
#include "hyperlayout/v1/worker.pb.h"

namespace hl::worker {

// Thread-safe.
class PriorAccess {
 public:
  virtual ~PriorAccess() = default;
  // What the engine reads (cached).
  virtual const priors::PriorSource& source() const = 0;
  // Stores a generated hyper-relation.
  [[nodiscard]] virtual absl::Status PutHyper(const priors::HyperRelation& relation) = 0;
  virtual hyperlayout::v1::CacheCounters counters() const = 0;
  // Warms the cache for a room about to be laid out (one batched fetch). Optional.
  virtual void Prefetch(const scene::Room& room) {}
  // Whether the priors can be reached now (one quick try): the worker asks while it takes no
  // tasks after an infrastructure failure.
  [[nodiscard]] virtual absl::Status Ping() { return absl::OkStatus(); }
};

// Builds the access for a connection; `store_channel` reaches the prior store service.
using PriorAccessFactory = std::function<absl::StatusOr<std::unique_ptr<PriorAccess>>(
    std::shared_ptr<grpc::Channel> store_channel)>;

// The store service over `store_channel` (store's RemotePriorSource) behind store's
// CachingPriorSource of `cache_bytes`.
PriorAccessFactory RemotePriorAccess(size_t cache_bytes);

// Like RemotePriorAccess, but every access the factory (and its copies) builds shares one cache:
// for workers in one process, as in embedded mode, so that what one fetched the others find. A
// new cache is made when the store serves another version than the shared one. Thread-safe.
PriorAccessFactory SharedRemotePriorAccess(size_t cache_bytes);

// Priors from a store in this process (tests; `store` outlives every access made).
class LocalPriorAccess final : public PriorAccess {
 public:
  LocalPriorAccess(const priors::PriorSource* source, priors::PriorSink* sink)
      : source_(source), sink_(sink) {}
  const priors::PriorSource& source() const override { return *source_; }
  absl::Status PutHyper(const priors::HyperRelation& relation) override {
    return sink_->PutHyper(relation);
  }
  hyperlayout::v1::CacheCounters counters() const override { return {}; }

 private:
  const priors::PriorSource* source_;
  priors::PriorSink* sink_;
};

}  // namespace hl::worker
