#include "store/caching_prior_source.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "store/prior_store.h"
#include "store/room_priors.h"
#include "tests/store/store_test_helpers.h"

namespace hl::store {
namespace {

using ::hl::store::testing::DeskChairLampModels;
using ::hl::store::testing::MakeChains;
using ::hl::store::testing::MakePairwise;
using ::hl::store::testing::MakeWall;

// Counts the calls that reach the wrapped source.
class CountingSource final : public priors::ForwardingPriorSource {
 public:
  explicit CountingSource(const priors::PriorSource* base) : ForwardingPriorSource(*base) {}
  int calls() const { return calls_.load(); }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view id) const override {
    ++calls_;
    return ForwardingPriorSource::GetModel(id);
  }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view d) const override {
    ++calls_;
    return ForwardingPriorSource::GetSecondaries(d);
  }
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view d, absl::string_view s) const override {
    ++calls_;
    return ForwardingPriorSource::GetPairwise(d, s);
  }
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view d, absl::string_view s) const override {
    ++calls_;
    return ForwardingPriorSource::GetChains(d, s);
  }
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& k) const override {
    ++calls_;
    return ForwardingPriorSource::GetHyper(k);
  }
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view d) const override {
    ++calls_;
    return ForwardingPriorSource::GetWall(d);
  }

 private:
  mutable std::atomic<int> calls_{0};
};

class CachingPriorSourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteBatch batch;
    batch.version = 1;
    batch.models = DeskChairLampModels();
    for (const char* s : {"a", "b", "c", "chair", "lamp"})
      batch.pairwise.push_back(MakePairwise("desk", s, 100));
    batch.chains = {MakeChains("desk", "chair")};
    batch.walls = {MakeWall("desk", 5)};
    ASSERT_TRUE(store_->Write(batch).ok());
    ASSERT_TRUE(store_->PutMeta({1, "", ""}).ok());
  }

  std::unique_ptr<PriorStore> store_ = NewMemoryStore();
  CountingSource counting_{store_.get()};
};

TEST_F(CachingPriorSourceTest, SecondReadIsAHitAndSkipsTheBase) {
  CachingPriorSource cache(&counting_);
  auto first = cache.GetPairwise("desk", "chair");
  auto second = cache.GetPairwise("desk", "chair");
  ASSERT_TRUE(first.ok() && second.ok() && *first && *second);
  EXPECT_EQ(first->get(), second->get());  // the same immutable value is shared
  EXPECT_EQ(counting_.calls(), 1);
  const auto c = cache.counters();
  EXPECT_EQ(c.hits, 1u);
  EXPECT_EQ(c.misses, 1u);
  EXPECT_EQ(c.entries, 1u);
  EXPECT_GE(c.bytes, 100 * sizeof(priors::RelativePose));
}

TEST_F(CachingPriorSourceTest, AbsentResultsAreCached) {
  CachingPriorSource cache(&counting_);
  for (int i = 0; i < 3; ++i) {
    auto model = cache.GetModel("unknown");
    ASSERT_TRUE(model.ok());
    EXPECT_EQ(*model, nullptr);
    auto wall = cache.GetWall("chair");
    ASSERT_TRUE(wall.ok());
    EXPECT_EQ(*wall, nullptr);
  }
  EXPECT_EQ(counting_.calls(), 2);
  EXPECT_EQ(cache.counters().hits, 4u);
}

TEST_F(CachingPriorSourceTest, AbsentHyperIsRefetchedUnlessConfigured) {
  const auto key = priors::HyperKey::Make("desk", {"lamp", "chair"});
  CachingPriorSource cache(&counting_);
  CacheOptions remember;
  remember.cache_absent_hyper = true;
  CachingPriorSource remembering(&counting_, remember);
  auto missing = cache.GetHyper(key);
  auto missing2 = remembering.GetHyper(key);
  ASSERT_TRUE(missing.ok() && missing2.ok());
  EXPECT_EQ(*missing, nullptr);
  priors::HyperRelation h;
  h.key = key;
  h.priors = {{0, 1}};
  ASSERT_TRUE(store_->PutHyper(h).ok());  // a generation task finished
  auto found = cache.GetHyper(key);
  ASSERT_TRUE(found.ok());
  ASSERT_NE(*found, nullptr);
  auto still_missing = remembering.GetHyper(key);
  ASSERT_TRUE(still_missing.ok());
  EXPECT_EQ(*still_missing, nullptr);
  // Present hyper-relations are cached.
  const int calls = counting_.calls();
  ASSERT_TRUE(cache.GetHyper(priors::HyperKey::Make("desk", {"chair", "lamp"})).ok());
  EXPECT_EQ(counting_.calls(), calls);
}

TEST_F(CachingPriorSourceTest, EvictsLeastRecentlyUsedByBytes) {
  // Measure one entry's charge, then allow room for exactly two.
  CachingPriorSource probe(&counting_);
  ASSERT_TRUE(probe.GetPairwise("desk", "a").ok());
  const size_t one = probe.counters().bytes;
  CacheOptions options;
  options.capacity_bytes = 2 * one + one / 2;
  CachingPriorSource cache(&counting_, options);
  ASSERT_TRUE(cache.GetPairwise("desk", "a").ok());
  ASSERT_TRUE(cache.GetPairwise("desk", "b").ok());
  ASSERT_TRUE(cache.GetPairwise("desk", "a").ok());  // a is now the most recent
  ASSERT_TRUE(cache.GetPairwise("desk", "c").ok());  // evicts b
  auto c = cache.counters();
  EXPECT_EQ(c.evictions, 1u);
  EXPECT_EQ(c.entries, 2u);
  EXPECT_LE(c.bytes, options.capacity_bytes);
  const int before = counting_.calls();
  ASSERT_TRUE(cache.GetPairwise("desk", "a").ok());
  ASSERT_TRUE(cache.GetPairwise("desk", "c").ok());
  EXPECT_EQ(counting_.calls(), before);  // both hits
  ASSERT_TRUE(cache.GetPairwise("desk", "b").ok());
  EXPECT_EQ(counting_.calls(), before + 1);  // b was gone
}

TEST_F(CachingPriorSourceTest, EntryLargerThanCapacityIsServedButNotKept) {
  CacheOptions options;
  options.capacity_bytes = 256;
  CachingPriorSource cache(&counting_, options);
  auto p = cache.GetPairwise("desk", "chair");
  ASSERT_TRUE(p.ok() && *p);
  EXPECT_EQ((*p)->poses.size(), 100u);
  EXPECT_EQ(cache.counters().entries, 0u);
  EXPECT_EQ(cache.counters().bytes, 0u);
}

TEST_F(CachingPriorSourceTest, NewVersionDoesNotSeeOldEntries) {
  CachingPriorSource cache(&counting_);
  auto v1 = cache.GetPairwise("desk", "chair");
  ASSERT_TRUE(v1.ok() && *v1);
  WriteBatch v2;
  v2.version = 2;
  v2.pairwise = {MakePairwise("desk", "chair", 3)};
  ASSERT_TRUE(store_->Write(v2).ok());
  ASSERT_TRUE(store_->PutMeta({2, "", ""}).ok());
  auto now = cache.GetPairwise("desk", "chair");
  ASSERT_TRUE(now.ok() && *now);
  EXPECT_EQ((*now)->poses.size(), 3u);
}

TEST_F(CachingPriorSourceTest, RoomBundleFillsTheCacheIncludingAbsentEntries) {
  const std::vector<std::string> room = {"desk", "chair", "chair", "lamp", "unknown"};
  auto bundle =
      FetchRoomPriors(counting_, room, {priors::HyperKey::Make("desk", {"chair", "lamp"})});
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  EXPECT_EQ(bundle->model_ids, (std::vector<std::string>{"chair", "desk", "lamp", "unknown"}));
  EXPECT_EQ(bundle->models.size(), 3u);
  EXPECT_EQ(bundle->pairwise.size(), 2u);  // desk->chair, desk->lamp (a, b, c are not in the room)
  EXPECT_EQ(bundle->chains.size(), 1u);
  EXPECT_EQ(bundle->walls.size(), 1u);
  EXPECT_TRUE(bundle->hyper.empty());

  CachingPriorSource cache(&counting_);
  cache.Insert(*bundle);
  const int before = counting_.calls();
  // What the engine reads: each model, and the priors of each pair its dominant's list names.
  for (const auto& a : bundle->model_ids) {
    ASSERT_TRUE(cache.GetModel(a).ok());
    ASSERT_TRUE(cache.GetWall(a).ok());
    auto secondaries = cache.GetSecondaries(a);
    ASSERT_TRUE(secondaries.ok());
    for (const auto& b : bundle->model_ids) {
      if (*secondaries == nullptr ||
          !std::binary_search((*secondaries)->begin(), (*secondaries)->end(), b)) {
        continue;
      }
      ASSERT_TRUE(cache.GetPairwise(a, b).ok());
      ASSERT_TRUE(cache.GetChains(a, b).ok());
    }
  }
  EXPECT_EQ(counting_.calls(), before);  // all answered from the bundle
  auto lamp = cache.GetPairwise("desk", "lamp");
  ASSERT_TRUE(lamp.ok() && *lamp);
  auto none = cache.GetChains("desk", "lamp");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, nullptr);
}

// A room of many models none of whose lists names the others makes entries linear in them, not
// one per pair: 500 such models made 250,000 entries and filled a worker's cache.
TEST_F(CachingPriorSourceTest, ARoomBundleMakesEntriesLinearInItsModels) {
  std::vector<std::string> room = {"desk", "chair", "lamp"};
  for (int i = 0; i < 300; ++i) room.push_back(absl::StrCat("unknown-", i));
  auto bundle = FetchRoomPriors(counting_, room, {});
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  CachingPriorSource cache(&counting_);
  cache.Insert(*bundle);
  // A model, a wall and a secondaries entry per model, and the few pairs the lists name.
  EXPECT_LE(cache.counters().entries, 3 * room.size() + 10);
  const int before = counting_.calls();
  auto desk_lamp = cache.GetPairwise("desk", "lamp");
  ASSERT_TRUE(desk_lamp.ok() && *desk_lamp);
  EXPECT_EQ(counting_.calls(), before);
}

TEST_F(CachingPriorSourceTest, ConcurrentReadersAgreeWithTheBase) {
  CacheOptions options;
  options.capacity_bytes = 4096;  // small: constant eviction under contention
  CachingPriorSource cache(&counting_, options);
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 500; ++i) {
        const char* s = i % 3 == 0 ? "a" : (i % 3 == 1 ? "b" : "lamp");
        auto p = cache.GetPairwise("desk", s);
        if (!p.ok() || !*p || (*p)->secondary != s || (*p)->poses.size() != 100) ++wrong;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
  const auto c = cache.counters();
  EXPECT_EQ(c.hits + c.misses, 2000u);
  EXPECT_LE(c.bytes, options.capacity_bytes);
}

}  // namespace
}  // namespace hl::store
