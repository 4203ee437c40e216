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

// The secondaries of a canonical key, '\0'-separated (ids never contain '\0').
std::string JoinSecondaries(const priors::HyperKey& key) {
  std::string out;
  for (const auto& s : key.secondaries) {
    out.append(s);
    out.push_back('\0');
  }
  return out;
}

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

std::string CachingPriorSource::Key(Kind kind, uint64_t version, absl::string_view a,
                                    absl::string_view b) {
  std::string key;
  key.reserve(10 + a.size() + b.size());
  key.push_back(static_cast<char>(kind));
  for (int i = 0; i < 8; ++i) key.push_back(static_cast<char>((version >> (8 * i)) & 0xff));
  key.append(a.data(), a.size());
  key.push_back('\0');
  key.append(b.data(), b.size());
  return key;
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

template <typename T, typename Fetch>
absl::StatusOr<std::shared_ptr<const T>> CachingPriorSource::GetOrFetch(const std::string& key,
                                                                        bool cache_absent,
                                                                        Fetch fetch) const {
  std::shared_ptr<const void> cached;
  if (Lookup(key, &cached)) return std::static_pointer_cast<const T>(cached);
  const uint64_t version_before = base_->version();
  absl::StatusOr<std::shared_ptr<const T>> fetched = fetch();
  if (!fetched.ok()) return fetched;
  // The key was built with the version read before the fetch; keep the result only if the base
  // did not move on meanwhile.
  if (base_->version() != version_before) return fetched;
  if (*fetched) {
    Put(key, *fetched, ApproximateBytes(**fetched));
  } else if (cache_absent) {
    Put(key, nullptr, 0);
  }
  return fetched;
}

absl::StatusOr<std::shared_ptr<const scene::Model>> CachingPriorSource::GetModel(
    absl::string_view model_id) const {
  return GetOrFetch<scene::Model>(Key(Kind::kModel, version(), model_id), true,
                                  [&] { return base_->GetModel(model_id); });
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> CachingPriorSource::GetSecondaries(
    absl::string_view dominant) const {
  return GetOrFetch<std::vector<std::string>>(Key(Kind::kSecondaries, version(), dominant), true,
                                              [&] { return base_->GetSecondaries(dominant); });
}

absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> CachingPriorSource::GetPairwise(
    absl::string_view dominant, absl::string_view secondary) const {
  return GetOrFetch<priors::PairwisePriors>(
      Key(Kind::kPairwise, version(), dominant, secondary), true,
      [&] { return base_->GetPairwise(dominant, secondary); });
}

absl::StatusOr<std::shared_ptr<const priors::PatternChains>> CachingPriorSource::GetChains(
    absl::string_view dominant, absl::string_view secondary) const {
  return GetOrFetch<priors::PatternChains>(Key(Kind::kChains, version(), dominant, secondary), true,
                                           [&] { return base_->GetChains(dominant, secondary); });
}

absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> CachingPriorSource::GetHyper(
    const priors::HyperKey& key) const {
  const auto canonical = priors::HyperKey::Make(key.dominant, key.secondaries);
  return GetOrFetch<priors::HyperRelation>(
      Key(Kind::kHyper, version(), canonical.dominant, JoinSecondaries(canonical)),
      options_.cache_absent_hyper, [&] { return base_->GetHyper(canonical); });
}

absl::StatusOr<std::shared_ptr<const priors::WallPriors>> CachingPriorSource::GetWall(
    absl::string_view dominant) const {
  return GetOrFetch<priors::WallPriors>(Key(Kind::kWall, version(), dominant), true,
                                        [&] { return base_->GetWall(dominant); });
}

void CachingPriorSource::Insert(const RoomPriors& bundle) {
  const uint64_t v = bundle.version;
  if (v != version()) return;
  absl::flat_hash_map<std::string, const scene::Model*> models;
  for (const auto& m : bundle.models) models[m->id] = m.get();
  for (const auto& m : bundle.models) Put(Key(Kind::kModel, v, m->id), m, ApproximateBytes(*m));
  absl::flat_hash_set<std::string> walls;
  for (const auto& w : bundle.walls) {
    walls.insert(w->model);
    Put(Key(Kind::kWall, v, w->model), w, ApproximateBytes(*w));
  }
  for (const auto& id : bundle.model_ids) {
    if (!models.contains(id)) Put(Key(Kind::kModel, v, id), nullptr, 0);
    if (!walls.contains(id)) Put(Key(Kind::kWall, v, id), nullptr, 0);
  }
  absl::flat_hash_set<std::string> have_chains;
  for (const auto& p : bundle.pairwise) {
    Put(Key(Kind::kPairwise, v, p->dominant, p->secondary), p, ApproximateBytes(*p));
  }
  for (const auto& c : bundle.chains) {
    have_chains.insert(Key(Kind::kChains, v, c->dominant, c->secondary));
    Put(Key(Kind::kChains, v, c->dominant, c->secondary), c, ApproximateBytes(*c));
  }
  // The secondaries lists are complete, so every other ordered pair of the bundle's models is
  // known to have no pairwise prior, and a pair with one but no chains has no chains.
  for (const auto& [dominant, secondaries] : bundle.secondaries) {
    Put(Key(Kind::kSecondaries, v, dominant), secondaries, ApproximateBytes(*secondaries));
    for (const auto& other : bundle.model_ids) {
      const bool paired = std::binary_search(secondaries->begin(), secondaries->end(), other);
      if (!paired) Put(Key(Kind::kPairwise, v, dominant, other), nullptr, 0);
      std::string chains_key = Key(Kind::kChains, v, dominant, other);
      if (!have_chains.contains(chains_key)) Put(chains_key, nullptr, 0);
    }
  }
  absl::flat_hash_set<std::string> have_hyper;
  for (const auto& h : bundle.hyper) {
    std::string key = Key(Kind::kHyper, v, h->key.dominant, JoinSecondaries(h->key));
    have_hyper.insert(key);
    Put(key, h, ApproximateBytes(*h));
  }
  if (options_.cache_absent_hyper) {
    for (const auto& k : bundle.hyper_keys) {
      std::string key = Key(Kind::kHyper, v, k.dominant, JoinSecondaries(k));
      if (!have_hyper.contains(key)) Put(key, nullptr, 0);
    }
  }
}

CacheCounters CachingPriorSource::counters() const {
  hl::base::MutexLock lock(&mu_);
  return counters_;
}

}  // namespace hl::store
