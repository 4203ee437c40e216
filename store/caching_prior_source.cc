#include "store/caching_prior_source.h"

#include <algorithm>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"

namespace hl::store {
namespace {

// Rough per-allocation overhead of a heap block plus the shared_ptr control block.
constexpr size_t kBlockOverhead = 48;
// The cache's own bookkeeping per entry: list node, index slot, key string header.
constexpr size_t kEntryOverhead = 128;

// The cache's name for GetSecondaries lists (not a kind: no kind has this name).
constexpr absl::string_view kSecondaries = "secondaries of";

size_t StringBytes(const std::string& s) { return sizeof(std::string) + s.capacity(); }

}  // namespace

size_t ApproximateBytes(const scene::Model& m) {
  return kBlockOverhead + sizeof(m) + m.id.capacity() + m.category.capacity();
}
size_t ApproximateBytes(const std::vector<std::string>& ids) {
  size_t bytes =
      kBlockOverhead + sizeof(ids);  // NOLINT(bugprone-sizeof-container): the vector itself
  for (const auto& s : ids) bytes += StringBytes(s);
  return bytes;
}
size_t ApproximateBytes(const priors::PairwisePriors& p) {
  return kBlockOverhead + sizeof(p) + p.dominant.capacity() + p.secondary.capacity() +
         p.poses.capacity() * sizeof(priors::RelativePose);
}
size_t ApproximateBytes(const priors::PatternChains& c) {
  size_t bytes = kBlockOverhead + sizeof(c) + c.dominant.capacity() + c.secondary.capacity();
  for (const auto& chain : c.chains) {
    bytes +=
        sizeof(chain) + chain.capacity() * sizeof(uint32_t);  // NOLINT(bugprone-sizeof-container)
  }
  return bytes;
}
size_t ApproximateBytes(const priors::HyperRelation& h) {
  size_t bytes = kBlockOverhead + sizeof(h) + h.key.dominant.capacity();
  for (const auto& s : h.key.secondaries) bytes += StringBytes(s);
  for (const auto& prior : h.priors) {
    bytes +=
        sizeof(prior) + prior.capacity() * sizeof(uint32_t);  // NOLINT(bugprone-sizeof-container)
  }
  return bytes;
}
size_t ApproximateBytes(const priors::WallPriors& w) {
  return kBlockOverhead + sizeof(w) + w.model.capacity() +
         w.samples.capacity() * sizeof(priors::WallSample);
}

CachingPriorSource::CachingPriorSource(const priors::PriorSource* base, CacheOptions options)
    : base_(base), options_(options) {}

std::string CachingPriorSource::EntryKey(absl::string_view kind, uint64_t version,
                                         absl::string_view key) {
  std::string out;
  out.reserve(kind.size() + 9 + key.size());
  out.append(kind.data(), kind.size());
  out.push_back('\0');
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((version >> (8 * i)) & 0xff));
  out.append(key.data(), key.size());
  return out;
}

bool CachingPriorSource::Lookup(const std::string& key, std::shared_ptr<const void>* value) const {
  hl::base::MutexLock lock(&mu_);
  auto it = index_.find(key);
  if (it == index_.end()) {
    ++counters_.misses;
    return false;
  }
  ++counters_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);
  *value = it->second->value;
  return true;
}

void CachingPriorSource::Put(const std::string& key, std::shared_ptr<const void> value,
                             size_t value_bytes) const {
  const size_t bytes = kEntryOverhead + key.size() + value_bytes;
  if (bytes > options_.capacity_bytes) return;
  hl::base::MutexLock lock(&mu_);
  auto it = index_.find(key);
  if (it != index_.end()) {
    // Another thread fetched the same entry meanwhile; the values are equal (immutable per
    // version), keep the one cached.
    lru_.splice(lru_.begin(), lru_, it->second);
    return;
  }
  lru_.push_front(Entry{key, std::move(value), bytes});
  index_.emplace(key, lru_.begin());
  counters_.bytes += bytes;
  ++counters_.entries;
  while (counters_.bytes > options_.capacity_bytes) {
    Entry& victim = lru_.back();
    counters_.bytes -= victim.bytes;
    --counters_.entries;
    ++counters_.evictions;
    index_.erase(victim.key);
    lru_.pop_back();
  }
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> CachingPriorSource::GetSecondaries(
    absl::string_view dominant) const {
  return GetOrFetch<std::vector<std::string>>(EntryKey(kSecondaries, version(), dominant), true,
                                              [&] { return base_->GetSecondaries(dominant); });
}

void CachingPriorSource::Insert(const RoomPriors& bundle) {
  const uint64_t v = bundle.version;
  if (v != version()) return;
  absl::flat_hash_map<std::string, const scene::Model*> models;
  for (const auto& m : bundle.models) models[m->id] = m.get();
  for (const auto& m : bundle.models) Put(EntryKey<ModelKind>(v, m->id), m, ApproximateBytes(*m));
  absl::flat_hash_set<std::string> walls;
  for (const auto& w : bundle.walls) {
    walls.insert(w->model);
    Put(EntryKey<WallKind>(v, w->model), w, ApproximateBytes(*w));
  }
  for (const auto& id : bundle.model_ids) {
    if (!models.contains(id)) Put(EntryKey<ModelKind>(v, id), nullptr, 0);
    if (!walls.contains(id)) Put(EntryKey<WallKind>(v, id), nullptr, 0);
  }
  absl::flat_hash_set<std::string> have_chains;
  for (const auto& p : bundle.pairwise) {
    Put(EntryKey<PairwiseKind>(v, {p->dominant, p->secondary}), p, ApproximateBytes(*p));
  }
  for (const auto& c : bundle.chains) {
    have_chains.insert(EntryKey<ChainsKind>(v, {c->dominant, c->secondary}));
    Put(EntryKey<ChainsKind>(v, {c->dominant, c->secondary}), c, ApproximateBytes(*c));
  }
  // The bundle holds the priors of every pair of its models that a secondaries list names, so
  // such a pair missing from it has none. Pairs no list names get no entry: the engine reads a
  // pair's priors only when the dominant's list names it, and an entry per pair of models would be
  // quadratic in them (a room of 500 models made 250,000 entries and filled the cache).
  absl::flat_hash_set<std::string> have_pairwise;
  for (const auto& p : bundle.pairwise) {
    have_pairwise.insert(EntryKey<PairwiseKind>(v, {p->dominant, p->secondary}));
  }
  for (const auto& [dominant, secondaries] : bundle.secondaries) {
    Put(EntryKey(kSecondaries, v, dominant), secondaries, ApproximateBytes(*secondaries));
    for (const auto& other : *secondaries) {
      if (!std::binary_search(bundle.model_ids.begin(), bundle.model_ids.end(), other)) continue;
      std::string pairwise_key = EntryKey<PairwiseKind>(v, {dominant, other});
      if (!have_pairwise.contains(pairwise_key)) Put(pairwise_key, nullptr, 0);
      std::string chains_key = EntryKey<ChainsKind>(v, {dominant, other});
      if (!have_chains.contains(chains_key)) Put(chains_key, nullptr, 0);
    }
  }
  absl::flat_hash_set<std::string> have_hyper;
  for (const auto& h : bundle.hyper) {
    std::string key = EntryKey<HyperKind>(v, h->key);
    have_hyper.insert(key);
    Put(key, h, ApproximateBytes(*h));
  }
  if (options_.cache_absent_hyper) {
    for (const auto& k : bundle.hyper_keys) {
      std::string key = EntryKey<HyperKind>(v, k);
      if (!have_hyper.contains(key)) Put(key, nullptr, 0);
    }
  }
}

CacheCounters CachingPriorSource::counters() const {
  hl::base::MutexLock lock(&mu_);
  return counters_;
}

}  // namespace hl::store
