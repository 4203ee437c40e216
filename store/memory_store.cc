// The in-memory fake of PriorStore. Each kind's table is an ordered map from the same keys the
// RocksDB store writes (prior_kind.h, internal/keys.h) to the same encoded values, so both iterate
// in the same order, isolate versions the same way and decode through the same path.
#include <algorithm>
#include <atomic>
#include <map>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/strings/match.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "store/internal/keys.h"
#include "store/prior_store.h"

namespace hl::store {
namespace {

using Table = std::map<std::string, std::string, std::less<>>;

class MemoryStore final : public PriorStore {
 public:
  uint64_t version() const override { return version_.load(std::memory_order_acquire); }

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
    for (auto& [name, table] : tables_) table.erase(table.begin(), table.lower_bound(end));
    meta_.erase(meta_.begin(), meta_.lower_bound(v));
    return absl::OkStatus();
  }

  absl::StatusOr<bool> ReadRaw(absl::string_view table, const std::string& key,
                               std::string* value) const override {
    hl::base::ReaderMutexLock lock(&mu_);
    auto t = tables_.find(table);
    if (t == tables_.end()) return false;
    auto it = t->second.find(key);
    if (it == t->second.end()) return false;
    *value = it->second;
    return true;
  }

  // Visits a snapshot of the matching entries, without holding the lock while calling `visit`
  // (the visitor may call back into the store).
  absl::Status ScanRaw(absl::string_view table, const std::string& prefix, bool,
                       const RawVisitor& visit) const override {
    std::vector<std::pair<std::string, std::string>> snapshot;
    {
      hl::base::ReaderMutexLock lock(&mu_);
      auto t = tables_.find(table);
      if (t == tables_.end()) return absl::OkStatus();
      for (auto it = t->second.lower_bound(prefix);
           it != t->second.end() && absl::StartsWith(it->first, prefix); ++it) {
        snapshot.emplace_back(*it);
      }
    }
    for (const auto& [key, value] : snapshot) HL_RETURN_IF_ERROR(visit(key, value));
    return absl::OkStatus();
  }

 protected:
  absl::Status WriteRaw(absl::Span<const RawEntry> entries) override {
    hl::base::MutexLock lock(&mu_);
    for (const auto& e : entries) {
      auto t = tables_.find(e.table);
      if (t == tables_.end()) t = tables_.emplace(std::string(e.table), Table()).first;
      t->second[e.key] = e.value;
    }
    return absl::OkStatus();
  }

 private:
  std::atomic<uint64_t> version_{0};
  mutable hl::base::Mutex mu_;
  std::map<std::string, Table, std::less<>> tables_ ABSL_GUARDED_BY(mu_);
  std::map<uint64_t, StoreMeta> meta_ ABSL_GUARDED_BY(mu_);
  uint64_t allocated_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

std::unique_ptr<PriorStore> NewMemoryStore() { return std::make_unique<MemoryStore>(); }

}  // namespace hl::store
