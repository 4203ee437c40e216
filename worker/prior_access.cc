#include "worker/prior_access.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "core/base/mutex.h"
#include "store/caching_prior_source.h"
#include "store/store_service.h"

namespace hl::worker {
namespace {

// The store service behind the bounded cache. Thread-safe.
class RemoteAccess final : public PriorAccess {
 public:
  RemoteAccess(std::unique_ptr<store::RemotePriorSource> remote, size_t cache_bytes)
      : remote_(std::move(remote)),
        cache_(remote_.get(), store::CacheOptions{.capacity_bytes = cache_bytes}) {}

  const priors::PriorSource& source() const override { return cache_; }
  absl::Status PutHyper(const priors::HyperRelation& relation) override {
    return remote_->PutHyper(relation);
  }
  absl::Status Ping() override { return remote_->Ping(absl::Seconds(2)); }

  hyperlayout::v1::CacheCounters counters() const override {
    store::CacheCounters c = cache_.counters();
    hyperlayout::v1::CacheCounters out;
    out.set_hits(static_cast<int64_t>(c.hits));
    out.set_misses(static_cast<int64_t>(c.misses));
    out.set_bytes(static_cast<int64_t>(c.bytes));
    return out;
  }

  // One GetRoomPriors RPC the first time a room brings models this worker has not fetched yet.
  void Prefetch(const scene::Room& room) override {
    std::vector<std::string> ids;
    for (const auto& o : room.objects) ids.push_back(o.model_id);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    {
      hl::base::MutexLock lock(&mu_);
      bool all_known = std::all_of(ids.begin(), ids.end(),
                                   [&](const std::string& id) { return prefetched_.contains(id); });
      if (all_known) return;
    }
    absl::StatusOr<store::RoomPriors> bundle = remote_->GetRoomPriors(ids);
    if (!bundle.ok()) return;  // the engine's point lookups report the error, if it persists
    cache_.Insert(*bundle);
    hl::base::MutexLock lock(&mu_);
    prefetched_.insert(ids.begin(), ids.end());
  }

 private:
  std::unique_ptr<store::RemotePriorSource> remote_;
  store::CachingPriorSource cache_;
  hl::base::Mutex mu_;
  absl::flat_hash_set<std::string> prefetched_ ABSL_GUARDED_BY(mu_);
};

// A handle on an access shared by several workers.
class SharedAccess final : public PriorAccess {
 public:
  explicit SharedAccess(std::shared_ptr<PriorAccess> shared) : shared_(std::move(shared)) {}
  const priors::PriorSource& source() const override { return shared_->source(); }
  absl::Status PutHyper(const priors::HyperRelation& relation) override {
    return shared_->PutHyper(relation);
  }
  hyperlayout::v1::CacheCounters counters() const override { return shared_->counters(); }
  void Prefetch(const scene::Room& room) override { shared_->Prefetch(room); }
  absl::Status Ping() override { return shared_->Ping(); }

 private:
  std::shared_ptr<PriorAccess> shared_;
};

}  // namespace

PriorAccessFactory SharedRemotePriorAccess(size_t cache_bytes) {
  struct State {
    hl::base::Mutex mu;
    std::shared_ptr<PriorAccess> access ABSL_GUARDED_BY(mu);
    uint64_t version ABSL_GUARDED_BY(mu) = 0;
  };
  auto state = std::make_shared<State>();
  return
      [cache_bytes, state](
          std::shared_ptr<grpc::Channel> channel) -> absl::StatusOr<std::unique_ptr<PriorAccess>> {
        absl::StatusOr<std::unique_ptr<store::RemotePriorSource>> remote =
            store::RemotePriorSource::Connect(std::move(channel));
        if (!remote.ok()) return remote.status();
        hl::base::MutexLock lock(&state->mu);
        if (!state->access || state->version != (*remote)->version()) {
          state->version = (*remote)->version();
          state->access = std::make_shared<RemoteAccess>(*std::move(remote), cache_bytes);
        }
        return std::unique_ptr<PriorAccess>(new SharedAccess(state->access));
      };
}

PriorAccessFactory RemotePriorAccess(size_t cache_bytes) {
  return
      [cache_bytes](
          std::shared_ptr<grpc::Channel> channel) -> absl::StatusOr<std::unique_ptr<PriorAccess>> {
        absl::StatusOr<std::unique_ptr<store::RemotePriorSource>> remote =
            store::RemotePriorSource::Connect(std::move(channel));
        if (!remote.ok()) return remote.status();
        return std::unique_ptr<PriorAccess>(new RemoteAccess(*std::move(remote), cache_bytes));
      };
}

}  // namespace hl::worker
