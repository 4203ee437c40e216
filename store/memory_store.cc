// The in-memory fake of PriorStore. Entries live in ordered maps keyed exactly like the RocksDB
// store's keys (internal/keys.h), so both iterate in the same order and isolate versions the same
// way.
#include <algorithm>
#include <atomic>
#include <map>

#include "absl/base/thread_annotations.h"
#include "absl/strings/match.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "store/internal/batch.h"
#include "store/internal/keys.h"
#include "store/prior_store.h"

namespace hl::store {
namespace {

template <typename T>
using Table = std::map<std::string, std::shared_ptr<const T>>;

class MemoryStore final : public PriorStore {
 public:
  uint64_t version() const override { return version_.load(std::memory_order_acquire); }

  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const override {
    hl::base::ReaderMutexLock lock(&mu_);
    return Find(models_, internal::ModelKey(version(), model_id));
  }

  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override {
    const std::string prefix = internal::DominantPrefix(version(), dominant);
    auto out = std::make_shared<std::vector<std::string>>();
    hl::base::ReaderMutexLock lock(&mu_);
    for (auto it = pairwise_.lower_bound(prefix);
         it != pairwise_.end() && absl::StartsWith(it->first, prefix); ++it) {
      out->emplace_back(internal::SecondaryOf(it->first, prefix.size()));
    }
    return std::shared_ptr<const std::vector<std::string>>(std::move(out));
  }

  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override {
    hl::base::ReaderMutexLock lock(&mu_);
    return Find(pairwise_, internal::PairKey(version(), dominant, secondary));
  }

  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override {
    hl::base::ReaderMutexLock lock(&mu_);
    return Find(chains_, internal::PairKey(version(), dominant, secondary));
  }

  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override {
    const auto canonical = priors::HyperKey::Make(key.dominant, key.secondaries);
    hl::base::ReaderMutexLock lock(&mu_);
    return Find(hyper_, internal::HyperStoreKey(version(), canonical));
  }

  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const override {
    hl::base::ReaderMutexLock lock(&mu_);
    return Find(walls_, internal::ModelKey(version(), dominant));
  }

  absl::StatusOr<StoreMeta> GetMeta() const override {
    hl::base::ReaderMutexLock lock(&mu_);
    auto it = meta_.find(version());
    if (it == meta_.end()) return StoreMeta{};
    return it->second;
  }

  absl::Status PutMeta(const StoreMeta& meta) override {
    if (meta.version == 0) return absl::InvalidArgumentError("meta: version must be non-zero");
    hl::base::MutexLock lock(&mu_);
    meta_[meta.version] = meta;
    version_.store(meta.version, std::memory_order_release);
    return absl::OkStatus();
  }

  absl::StatusOr<uint64_t> AllocateVersion() override {
    hl::base::MutexLock lock(&mu_);
    allocated_ = std::max(allocated_, version()) + 1;
    return allocated_;
  }

  absl::Status DropVersionsBelow(uint64_t v) override {
    if (version() < v) {
      return absl::FailedPreconditionError("DropVersionsBelow: would drop the current version");
    }
    const std::string end = internal::VersionPrefix(v);
    hl::base::MutexLock lock(&mu_);
    models_.erase(models_.begin(), models_.lower_bound(end));
    pairwise_.erase(pairwise_.begin(), pairwise_.lower_bound(end));
    chains_.erase(chains_.begin(), chains_.lower_bound(end));
    hyper_.erase(hyper_.begin(), hyper_.lower_bound(end));
    walls_.erase(walls_.begin(), walls_.lower_bound(end));
    meta_.erase(meta_.begin(), meta_.lower_bound(v));
    return absl::OkStatus();
  }

  absl::Status Write(const WriteBatch& batch) override {
    HL_RETURN_IF_ERROR(internal::ValidateBatch(batch));
    const uint64_t v = batch.version != 0 ? batch.version : version();
    // Canonicalise outside the lock; the batch is applied as one step under it.
    std::vector<std::pair<std::string, std::shared_ptr<const priors::HyperRelation>>> hyper;
    for (const auto& h : batch.hyper) {
      HL_ASSIGN_OR_RETURN(auto canonical, CanonicalHyperRelation(h));
      canonical.prior_version = v;
      std::string key = internal::HyperStoreKey(v, canonical.key);
      hyper.emplace_back(std::move(key),
                         std::make_shared<const priors::HyperRelation>(std::move(canonical)));
    }
    hl::base::MutexLock lock(&mu_);
    for (const auto& m : batch.models) models_[internal::ModelKey(v, m.id)] = Share(m);
    for (const auto& p : batch.pairwise) {
      auto copy = p;
      copy.samples_kept = static_cast<uint32_t>(copy.poses.size());
      pairwise_[internal::PairKey(v, p.dominant, p.secondary)] = Share(std::move(copy));
    }
    for (const auto& c : batch.chains)
      chains_[internal::PairKey(v, c.dominant, c.secondary)] = Share(c);
    for (auto& [key, value] : hyper) hyper_[key] = std::move(value);
    for (const auto& w : batch.walls) walls_[internal::ModelKey(v, w.model)] = Share(w);
    return absl::OkStatus();
  }

  absl::Status VisitModels(const Visitor<scene::Model>& visit) const override {
    return Visit(models_, internal::VersionPrefix(version()), visit);
  }
  absl::Status VisitPairwise(absl::string_view dominant,
                             const Visitor<priors::PairwisePriors>& visit) const override {
    return Visit(pairwise_, Prefix(dominant), visit);
  }
  absl::Status VisitChains(absl::string_view dominant,
                           const Visitor<priors::PatternChains>& visit) const override {
    return Visit(chains_, Prefix(dominant), visit);
  }
  absl::Status VisitHyper(absl::string_view dominant,
                          const Visitor<priors::HyperRelation>& visit) const override {
    return Visit(hyper_, Prefix(dominant), visit);
  }
  absl::Status VisitWalls(absl::string_view dominant,
                          const Visitor<priors::WallPriors>& visit) const override {
    if (dominant.empty()) return Visit(walls_, internal::VersionPrefix(version()), visit);
    HL_ASSIGN_OR_RETURN(auto wall, GetWall(dominant));
    return wall ? visit(*wall) : absl::OkStatus();
  }

 private:
  template <typename T>
  static std::shared_ptr<const T> Share(T value) {
    return std::make_shared<const T>(std::move(value));
  }

  template <typename T>
  static absl::StatusOr<std::shared_ptr<const T>> Find(const Table<T>& table,
                                                       const std::string& key) {
    auto it = table.find(key);
    if (it == table.end()) return std::shared_ptr<const T>();
    return it->second;
  }

  std::string Prefix(absl::string_view dominant) const {
    return dominant.empty() ? internal::VersionPrefix(version())
                            : internal::DominantPrefix(version(), dominant);
  }

  // Visits a snapshot of the matching entries, without holding the lock while calling `visit`
  // (the visitor may call back into the store).
  template <typename T>
  absl::Status Visit(const Table<T>& table, const std::string& prefix,
                     const Visitor<T>& visit) const {
    std::vector<std::shared_ptr<const T>> snapshot;
    {
      hl::base::ReaderMutexLock lock(&mu_);
      for (auto it = table.lower_bound(prefix);
           it != table.end() && absl::StartsWith(it->first, prefix); ++it) {
        snapshot.push_back(it->second);
      }
    }
    for (const auto& entry : snapshot) HL_RETURN_IF_ERROR(visit(*entry));
    return absl::OkStatus();
  }

  std::atomic<uint64_t> version_{0};
  mutable hl::base::Mutex mu_;
  Table<scene::Model> models_ ABSL_GUARDED_BY(mu_);
  Table<priors::PairwisePriors> pairwise_ ABSL_GUARDED_BY(mu_);
  Table<priors::PatternChains> chains_ ABSL_GUARDED_BY(mu_);
  Table<priors::HyperRelation> hyper_ ABSL_GUARDED_BY(mu_);
  Table<priors::WallPriors> walls_ ABSL_GUARDED_BY(mu_);
  std::map<uint64_t, StoreMeta> meta_ ABSL_GUARDED_BY(mu_);
  uint64_t allocated_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

std::unique_ptr<PriorStore> NewMemoryStore() { return std::make_unique<MemoryStore>(); }

}  // namespace hl::store
