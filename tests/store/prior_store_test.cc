// The shared PriorStore suite: the in-memory fake and the RocksDB store must behave the same.
// RocksDB-only properties (persistence, corruption, read-only) follow the shared suite.
#include "store/prior_store.h"

#include <atomic>
#include <filesystem>
#include <functional>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "store/internal/keys.h"
#include "store/record_convert.h"
#include "store/rocksdb_store.h"
#include "tests/store/store_test_helpers.h"
#include "tests/testing/scene_builders.h"

namespace hl::store {
namespace {

using ::hl::store::testing::MakeChains;
using ::hl::store::testing::MakePairwise;
using ::hl::store::testing::MakeWall;
using ::hl::testing::MakeModel;
using ::testing::ElementsAre;

std::string FreshDir(const std::string& name) {
  static std::atomic<int> counter{0};
  const auto dir =
      std::filesystem::path(::testing::TempDir()) /
      ("hl_store_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  return dir.string();
}

struct StoreKind {
  std::string name;
  std::function<std::unique_ptr<PriorStore>(const std::string& dir)> open;
};

class PriorStoreTest : public ::testing::TestWithParam<StoreKind> {
 protected:
  void SetUp() override {
    dir_ = FreshDir(GetParam().name);
    store_ = GetParam().open(dir_);
    ASSERT_NE(store_, nullptr);
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  std::string dir_;
  std::unique_ptr<PriorStore> store_;
};

TEST_P(PriorStoreTest, EmptyStoreHasVersionZeroAndNoEntries) {
  EXPECT_EQ(store_->version(), 0u);
  auto stats = store_->Stats();
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->models + stats->pairwise + stats->chains + stats->hyper + stats->wall, 0u);
}

TEST_P(PriorStoreTest, ModelRoundTrip) {
  scene::Model desk = MakeModel("104", "Desk", {1.2, 0.75, 0.7}, scene::Tier::kFloor, true);
  desk.tier = scene::Tier::kFloor;
  scene::Model lamp = MakeModel("s__7", "Lamp", {0.2, 0.75, 0.2});
  lamp.tier = scene::Tier::kSurface;
  ASSERT_TRUE(store_->PutModels({desk, lamp}).ok());
  auto got = store_->GetModel("s__7");
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_NE(*got, nullptr);
  EXPECT_EQ((*got)->id, "s__7");
  EXPECT_EQ((*got)->category, "Lamp");
  EXPECT_EQ((*got)->bbox, lamp.bbox);
  EXPECT_EQ((*got)->tier, scene::Tier::kSurface);
  EXPECT_FALSE((*got)->dominant);
  auto got_desk = store_->GetModel("104");
  ASSERT_TRUE(got_desk.ok() && *got_desk);
  EXPECT_TRUE((*got_desk)->dominant);
}

TEST_P(PriorStoreTest, PairwiseRoundTripKeepsPosesBitExact) {
  auto p = MakePairwise("104", "s__574", 5, 3);
  p.poses[2] = {0.1 + 0.2, 1.0 / 3.0, -0.7098963727356307, -3.141592653589793};
  ASSERT_TRUE(store_->PutPairwise(p).ok());
  auto got = store_->GetPairwise("104", "s__574");
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_NE(*got, nullptr);
  EXPECT_EQ((*got)->dominant, "104");
  EXPECT_EQ((*got)->secondary, "s__574");
  EXPECT_EQ((*got)->poses, p.poses);
  EXPECT_EQ((*got)->samples_kept, 5u);
  EXPECT_EQ((*got)->samples_removed, 3u);
}

TEST_P(PriorStoreTest, ChainsRoundTrip) {
  auto c = MakeChains("table", "chair");
  ASSERT_TRUE(store_->PutChains(c).ok());
  auto got = store_->GetChains("table", "chair");
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ((*got)->chains, c.chains);
  EXPECT_EQ((*got)->Capacity(), 3u);
}

TEST_P(PriorStoreTest, WallRoundTrip) {
  auto w = MakeWall("bed", 4);
  ASSERT_TRUE(store_->PutWall(w).ok());
  auto got = store_->GetWall("bed");
  ASSERT_TRUE(got.ok() && *got);
  ASSERT_EQ((*got)->samples.size(), 4u);
  EXPECT_EQ((*got)->samples[3].distance, w.samples[3].distance);
  EXPECT_EQ((*got)->samples[3].orientation, w.samples[3].orientation);
}

TEST_P(PriorStoreTest, HyperRoundTripUnderCurrentVersion) {
  ASSERT_TRUE(store_->PutMeta({7, "p", "d"}).ok());
  priors::HyperRelation h;
  h.key = priors::HyperKey::Make("desk", {"chair", "lamp"});
  h.priors = {{0, 1}, {2, 3}};
  ASSERT_TRUE(store_->PutHyper(h).ok());
  auto got = store_->GetHyper(h.key);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ((*got)->key, h.key);
  EXPECT_EQ((*got)->prior_version, 7u);
  EXPECT_EQ((*got)->priors, h.priors);
}

// A hyper write names the version it was generated against: the current one is written, an older
// one (no longer served) is dropped, and one not yet published is refused, so that no writer puts
// entries into a version that learning is still writing.
TEST_P(PriorStoreTest, HyperWritesGoToTheCurrentVersionOnly) {
  ASSERT_TRUE(store_->PutMeta({7, "p", "d"}).ok());
  priors::HyperRelation h;
  h.key = priors::HyperKey::Make("desk", {"chair", "lamp"});
  h.priors = {{0, 1}};
  h.prior_version = 8;
  const absl::Status ahead = store_->PutHyper(h);
  EXPECT_EQ(ahead.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(ahead.message()),
              ::testing::HasSubstr("prior version 8 is not published"));
  h.prior_version = 6;
  ASSERT_TRUE(store_->PutHyper(h).ok());
  auto got = store_->GetHyper(h.key);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(*got, nullptr) << "a relation of version 6 is not written under 7";
  h.prior_version = 7;
  ASSERT_TRUE(store_->PutHyper(h).ok());
  got = store_->GetHyper(h.key);
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_EQ((*got)->prior_version, 7u);
}

TEST_P(PriorStoreTest, HyperKeyIsCanonicalSortedMultiset) {
  priors::HyperRelation h;
  h.key.dominant = "desk";
  h.key.secondaries = {"lamp", "chair", "chair"};  // not sorted: the store sorts it
  h.priors = {{10, 20, 30}, {11, 21, 31}};
  ASSERT_TRUE(store_->PutHyper(h).ok());

  priors::HyperKey lookup;
  lookup.dominant = "desk";
  lookup.secondaries = {"chair", "lamp", "chair"};
  auto got = store_->GetHyper(lookup);
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_NE(*got, nullptr);
  EXPECT_THAT((*got)->key.secondaries, ElementsAre("chair", "chair", "lamp"));
  // Each hyper-prior's indices followed their secondaries: lamp's index is last now.
  EXPECT_THAT((*got)->priors[0], ElementsAre(20, 30, 10));
  EXPECT_THAT((*got)->priors[1], ElementsAre(21, 31, 11));
  // A different multiset is a different key.
  auto other = store_->GetHyper(priors::HyperKey::Make("desk", {"chair", "lamp"}));
  ASSERT_TRUE(other.ok());
  EXPECT_EQ(*other, nullptr);
}

TEST_P(PriorStoreTest, HyperWithWrongRowLengthIsInvalidArgument) {
  priors::HyperRelation h;
  h.key = priors::HyperKey::Make("desk", {"chair", "lamp"});
  h.priors = {{0, 1}, {2}};
  auto status = store_->PutHyper(h);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("priors[1]"));
}

TEST_P(PriorStoreTest, AbsentEntriesAreOkNullptr) {
  ASSERT_TRUE(store_->PutPairwise(MakePairwise("a", "b", 2)).ok());
  auto model = store_->GetModel("nope");
  auto pair = store_->GetPairwise("a", "c");
  auto reversed = store_->GetPairwise("b", "a");
  auto chains = store_->GetChains("a", "b");
  auto hyper = store_->GetHyper(priors::HyperKey::Make("a", {"b", "c"}));
  auto wall = store_->GetWall("a");
  auto secondaries = store_->GetSecondaries("zzz");
  ASSERT_TRUE(model.ok() && pair.ok() && reversed.ok() && chains.ok() && hyper.ok() && wall.ok() &&
              secondaries.ok());
  EXPECT_EQ(*model, nullptr);
  EXPECT_EQ(*pair, nullptr);
  EXPECT_EQ(*reversed, nullptr);
  EXPECT_EQ(*chains, nullptr);
  EXPECT_EQ(*hyper, nullptr);
  EXPECT_EQ(*wall, nullptr);
  ASSERT_NE(*secondaries, nullptr);
  EXPECT_TRUE((*secondaries)->empty());
}

TEST_P(PriorStoreTest, GetSecondariesIsSortedAndStopsAtTheDominant) {
  WriteBatch batch;
  for (const char* s : {"s__9", "107", "chair", "105"})
    batch.pairwise.push_back(MakePairwise("10", s, 1));
  // Dominants whose ids extend "10" must not leak into its prefix.
  batch.pairwise.push_back(MakePairwise("104", "lamp", 1));
  batch.pairwise.push_back(MakePairwise("1", "x", 1));
  ASSERT_TRUE(store_->Write(batch).ok());
  auto got = store_->GetSecondaries("10");
  ASSERT_TRUE(got.ok() && *got);
  EXPECT_THAT(**got, ElementsAre("105", "107", "chair", "s__9"));
  auto got104 = store_->GetSecondaries("104");
  ASSERT_TRUE(got104.ok() && *got104);
  EXPECT_THAT(**got104, ElementsAre("lamp"));
}

TEST_P(PriorStoreTest, VersionsAreIsolated) {
  WriteBatch v1;
  v1.version = 1;
  v1.models.push_back(MakeModel("desk", "Desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
  v1.pairwise.push_back(MakePairwise("desk", "chair", 3));
  v1.walls.push_back(MakeWall("desk", 2));
  ASSERT_TRUE(store_->Write(v1).ok());
  ASSERT_TRUE(store_->PutMeta({1, "v1 params", "digest1"}).ok());
  EXPECT_EQ(store_->version(), 1u);
  auto pair1 = store_->GetPairwise("desk", "chair");
  ASSERT_TRUE(pair1.ok() && *pair1);

  WriteBatch v2;
  v2.version = 2;
  v2.pairwise.push_back(MakePairwise("desk", "lamp", 4));
  ASSERT_TRUE(store_->Write(v2).ok());
  // Not published yet: version 1 still serves and version 2's entry is invisible.
  auto lamp_early = store_->GetPairwise("desk", "lamp");
  ASSERT_TRUE(lamp_early.ok());
  EXPECT_EQ(*lamp_early, nullptr);

  ASSERT_TRUE(store_->PutMeta({2, "v2 params", "digest2"}).ok());
  EXPECT_EQ(store_->version(), 2u);
  auto chair = store_->GetPairwise("desk", "chair");
  auto model = store_->GetModel("desk");
  auto wall = store_->GetWall("desk");
  auto lamp = store_->GetPairwise("desk", "lamp");
  auto secondaries = store_->GetSecondaries("desk");
  ASSERT_TRUE(chair.ok() && model.ok() && wall.ok() && lamp.ok() && secondaries.ok());
  EXPECT_EQ(*chair, nullptr);
  EXPECT_EQ(*model, nullptr);
  EXPECT_EQ(*wall, nullptr);
  ASSERT_NE(*lamp, nullptr);
  EXPECT_EQ((*lamp)->poses.size(), 4u);
  EXPECT_THAT(**secondaries, ElementsAre("lamp"));
  auto stats = store_->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->models, 0u);
  EXPECT_EQ(stats->pairwise, 1u);
  EXPECT_EQ(stats->meta.learn_params, "v2 params");
}

TEST_P(PriorStoreTest, DropVersionsBelowDeletesOnlyOlderVersions) {
  for (uint64_t v : {1, 2, 3}) {
    WriteBatch batch;
    batch.version = v;
    batch.pairwise.push_back(MakePairwise("desk", "chair" + std::to_string(v), 2));
    batch.walls.push_back(MakeWall("desk", 1));
    ASSERT_TRUE(store_->Write(batch).ok());
    ASSERT_TRUE(store_->PutMeta({v, "", ""}).ok());
  }
  EXPECT_EQ(store_->DropVersionsBelow(4).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(store_->DropVersionsBelow(3).ok());
  auto current = store_->GetPairwise("desk", "chair3");
  ASSERT_TRUE(current.ok() && *current);
  auto meta = store_->GetMeta();
  ASSERT_TRUE(meta.ok());
  EXPECT_EQ(meta->version, 3u);
  // Going back to version 2 shows it is gone.
  ASSERT_TRUE(store_->PutMeta({2, "", ""}).ok());
  auto old = store_->GetPairwise("desk", "chair2");
  auto wall = store_->GetWall("desk");
  ASSERT_TRUE(old.ok() && wall.ok());
  EXPECT_EQ(*old, nullptr);
  EXPECT_EQ(*wall, nullptr);
}

TEST_P(PriorStoreTest, MetaRoundTripAndVersionZeroRejected) {
  auto empty = store_->GetMeta();
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->version, 0u);
  ASSERT_TRUE(store_->PutMeta({3, "rho_min=2 w_theta=1", "fnv:1234"}).ok());
  auto meta = store_->GetMeta();
  ASSERT_TRUE(meta.ok()) << meta.status();
  EXPECT_EQ(meta->version, 3u);
  EXPECT_EQ(meta->learn_params, "rho_min=2 w_theta=1");
  EXPECT_EQ(meta->corpus_digest, "fnv:1234");
  EXPECT_EQ(store_->PutMeta({0, "", ""}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->version(), 3u);
}

TEST_P(PriorStoreTest, AllocateVersionNeverRepeatsAndPassesTheCurrentVersion) {
  auto first = store_->AllocateVersion();
  auto second = store_->AllocateVersion();  // the first run "died" unpublished
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(*first, 1u);
  EXPECT_EQ(*second, 2u);
  ASSERT_TRUE(store_->PutMeta({10, "", ""}).ok());
  auto third = store_->AllocateVersion();
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(*third, 11u);
  EXPECT_EQ(store_->version(), 10u);  // allocating does not publish
}

TEST_P(PriorStoreTest, VisitorsWalkInKeyOrderAndFilterByDominant) {
  WriteBatch batch;
  batch.pairwise = {MakePairwise("b", "y", 1), MakePairwise("a", "z", 2),
                    MakePairwise("a", "y", 3)};
  batch.chains = {MakeChains("b", "y"), MakeChains("a", "y")};
  batch.walls = {MakeWall("b", 1), MakeWall("a", 1)};
  batch.models = {MakeModel("m2", "Chair", {0.4, 0.75, 0.4}),
                  MakeModel("m1", "Chair", {0.4, 0.75, 0.4})};
  ASSERT_TRUE(store_->Write(batch).ok());
  std::vector<std::string> seen;
  ASSERT_TRUE(store_
                  ->Visit<PairwiseKind>("",
                                        [&](const priors::PairwisePriors& p) {
                                          seen.push_back(p.dominant + ">" + p.secondary);
                                          return absl::OkStatus();
                                        })
                  .ok());
  EXPECT_THAT(seen, ElementsAre("a>y", "a>z", "b>y"));
  seen.clear();
  ASSERT_TRUE(store_
                  ->Visit<ChainsKind>("b",
                                      [&](const priors::PatternChains& c) {
                                        seen.push_back(c.dominant + ">" + c.secondary);
                                        return absl::OkStatus();
                                      })
                  .ok());
  EXPECT_THAT(seen, ElementsAre("b>y"));
  seen.clear();
  ASSERT_TRUE(store_
                  ->Visit<ModelKind>("",
                                     [&](const scene::Model& m) {
                                       seen.push_back(m.id);
                                       return absl::OkStatus();
                                     })
                  .ok());
  EXPECT_THAT(seen, ElementsAre("m1", "m2"));
  // A visitor's error stops the walk and comes back.
  int calls = 0;
  auto status = store_->Visit<WallKind>("", [&](const priors::WallPriors&) {
    ++calls;
    return absl::CancelledError("stop");
  });
  EXPECT_EQ(status.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(calls, 1);

  auto stats = store_->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->models, 2u);
  EXPECT_EQ(stats->pairwise, 3u);
  EXPECT_EQ(stats->pairwise_samples, 6u);
  EXPECT_EQ(stats->chains, 2u);
  EXPECT_EQ(stats->wall, 2u);
  ASSERT_EQ(stats->pairs.size(), 3u);
  EXPECT_EQ(stats->pairs[1].secondary, "z");
  EXPECT_EQ(stats->pairs[1].count, 2u);
}

TEST_P(PriorStoreTest, BadEntriesAreRejectedWithTheirName) {
  auto nan = MakePairwise("desk", "chair", 3);
  nan.poses[1].z = std::nan("");
  auto status = store_->PutPairwise(nan);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("poses[1]"));
  EXPECT_EQ(store_->PutModel(MakeModel("", "Desk", {2, 0.75, 2}, scene::Tier::kFloor, true)).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->PutWall(MakeWall(std::string("a\0b", 3), 1)).code(),
            absl::StatusCode::kInvalidArgument);
  // A rejected batch writes nothing.
  WriteBatch batch;
  batch.pairwise = {MakePairwise("desk", "lamp", 1), nan};
  EXPECT_FALSE(store_->Write(batch).ok());
  auto lamp = store_->GetPairwise("desk", "lamp");
  ASSERT_TRUE(lamp.ok());
  EXPECT_EQ(*lamp, nullptr);
}

TEST_P(PriorStoreTest, ConcurrentReadersSeeCompleteEntries) {
  ASSERT_TRUE(store_->PutPairwise(MakePairwise("desk", "chair", 50)).ok());
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  threads.reserve(4);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) {
        if (t == 0) {
          if (!store_->PutWall(MakeWall("w" + std::to_string(i), 3)).ok()) ++failures;
          continue;
        }
        auto p = store_->GetPairwise("desk", "chair");
        if (!p.ok() || *p == nullptr || (*p)->poses.size() != 50) ++failures;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
  auto stats = store_->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->wall, 200u);
}

std::unique_ptr<PriorStore> OpenRocks(const std::string& dir) {
  auto store = OpenRocksDbStore(dir);
  EXPECT_TRUE(store.ok()) << store.status();
  return store.ok() ? std::move(store).value() : nullptr;
}

INSTANTIATE_TEST_SUITE_P(
    AllStores, PriorStoreTest,
    ::testing::Values(StoreKind{"memory", [](const std::string&) { return NewMemoryStore(); }},
                      StoreKind{"rocksdb", OpenRocks}),
    [](const ::testing::TestParamInfo<StoreKind>& param) { return param.param.name; });

class RocksDbStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = FreshDir("rocks_only"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RocksDbStoreTest, EntriesAndVersionPersistAcrossReopen) {
  {
    auto store = OpenRocks(dir_);
    ASSERT_NE(store, nullptr);
    WriteBatch batch;
    batch.version = 5;
    batch.models.push_back(MakeModel("desk", "Desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
    batch.pairwise.push_back(MakePairwise("desk", "chair", 7, 2));
    batch.chains.push_back(MakeChains("desk", "chair"));
    batch.walls.push_back(MakeWall("desk", 3));
    ASSERT_TRUE(store->Write(batch).ok());
    ASSERT_TRUE(store->PutMeta({5, "params", "digest"}).ok());
    priors::HyperRelation h;
    h.key = priors::HyperKey::Make("desk", {"chair", "lamp"});
    h.priors = {{1, 2}};
    ASSERT_TRUE(store->PutHyper(h).ok());
    ASSERT_TRUE(store->AllocateVersion().ok());  // 6, never published
  }
  {
    auto store = OpenRocks(dir_);
    ASSERT_NE(store, nullptr);
    auto next = store->AllocateVersion();
    ASSERT_TRUE(next.ok());
    EXPECT_EQ(*next, 7u);
  }
  RocksDbStoreOptions options;
  options.read_only = true;
  auto reopened = OpenRocksDbStore(dir_, options);
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  auto& store = **reopened;
  EXPECT_EQ(store.version(), 5u);
  auto meta = store.GetMeta();
  ASSERT_TRUE(meta.ok());
  EXPECT_EQ(meta->corpus_digest, "digest");
  auto pair = store.GetPairwise("desk", "chair");
  ASSERT_TRUE(pair.ok() && *pair);
  EXPECT_EQ((*pair)->poses, MakePairwise("desk", "chair", 7).poses);
  EXPECT_EQ((*pair)->samples_removed, 2u);
  auto hyper = store.GetHyper(priors::HyperKey::Make("desk", {"lamp", "chair"}));
  ASSERT_TRUE(hyper.ok() && *hyper);
  EXPECT_EQ((*hyper)->prior_version, 5u);
  auto stats = store.Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->models, 1u);
  EXPECT_EQ(stats->chains, 1u);
  EXPECT_EQ(stats->hyper, 1u);
  EXPECT_EQ(stats->wall, 1u);
}

TEST_F(RocksDbStoreTest, ReadOnlyStoreRefusesWrites) {
  { ASSERT_NE(OpenRocks(dir_), nullptr); }
  RocksDbStoreOptions options;
  options.read_only = true;
  auto store = OpenRocksDbStore(dir_, options);
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->PutWall(MakeWall("a", 1)).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*store)->PutMeta({1, "", ""}).code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(RocksDbStoreTest, MissingStoreWithoutCreateIsAnError) {
  RocksDbStoreOptions options;
  options.create_if_missing = false;
  auto store = OpenRocksDbStore(dir_, options);
  EXPECT_EQ(store.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(store.status().message()), ::testing::HasSubstr(dir_));
  // A mistyped path leaves nothing behind, read-only or not.
  EXPECT_FALSE(std::filesystem::exists(dir_));
  options.read_only = true;
  EXPECT_EQ(OpenRocksDbStore(dir_, options).status().code(), absl::StatusCode::kNotFound);
  EXPECT_FALSE(std::filesystem::exists(dir_));
}

// require_published refuses a store that serves no version (its learning never finished), naming
// it, read-only or not; once a version is published the same open succeeds.
TEST_F(RocksDbStoreTest, RequirePublishedRefusesAStoreWithNoPublishedVersion) {
  {
    auto store = OpenRocks(dir_);
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(store->PutWall(MakeWall("a", 1)).ok());  // written, never published
  }
  RocksDbStoreOptions options;
  options.require_published = true;
  for (bool read_only : {false, true}) {
    options.read_only = read_only;
    auto refused = OpenRocksDbStore(dir_, options);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << read_only;
    EXPECT_THAT(std::string(refused.status().message()),
                ::testing::AllOf(::testing::HasSubstr(dir_), ::testing::HasSubstr("published")));
  }
  {
    auto store = OpenRocks(dir_);
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(store->PutMeta({1, "test", ""}).ok());
  }
  for (bool read_only : {false, true}) {
    options.read_only = read_only;
    auto opened = OpenRocksDbStore(dir_, options);
    ASSERT_TRUE(opened.ok()) << opened.status();
    EXPECT_EQ((*opened)->version(), 1u);
  }
}

// Overwrites the raw value under `key` in column family `family` of the closed DB at `dir`.
void WriteRaw(const std::string& dir, const std::string& family, const std::string& key,
              const std::string& value) {
  std::vector<rocksdb::ColumnFamilyDescriptor> families;
  families.emplace_back(rocksdb::kDefaultColumnFamilyName, rocksdb::ColumnFamilyOptions());
  for (const char* name : kColumnFamilies)
    families.emplace_back(name, rocksdb::ColumnFamilyOptions());
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* db = nullptr;
  ASSERT_TRUE(rocksdb::DB::Open(rocksdb::DBOptions(), dir, families, &handles, &db).ok());
  size_t index = 0;
  for (size_t i = 0; i < handles.size(); ++i) {
    if (handles[i]->GetName() == family) index = i;
  }
  ASSERT_GT(index, 0u);
  ASSERT_TRUE(db->Put(rocksdb::WriteOptions(), handles[index], key, value).ok());
  for (auto* h : handles) ASSERT_TRUE(db->DestroyColumnFamilyHandle(h).ok());
  delete db;
}

TEST_F(RocksDbStoreTest, CorruptedValuesAreDataLoss) {
  {
    auto store = OpenRocks(dir_);
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(store->PutPairwise(MakePairwise("desk", "chair", 4)).ok());
    ASSERT_TRUE(store->PutPairwise(MakePairwise("desk", "lamp", 4)).ok());
    ASSERT_TRUE(
        store->PutModel(MakeModel("desk", "Desk", {2, 0.75, 2}, scene::Tier::kFloor, true)).ok());
  }
  const std::string chair_key = internal::PairKey(0, "desk", "chair");
  WriteRaw(dir_, "pairwise", chair_key, "garbage that is no record");
  // A well-formed value filed under another key is corrupt too.
  {
    auto other = internal::EncodeValue(
        ToRecord(MakeModel("sofa", "Sofa", {2, 0.75, 1}, scene::Tier::kFloor, true)));
    WriteRaw(dir_, "models", internal::ModelKey(0, "desk"), other);
  }
  auto store = OpenRocks(dir_);
  ASSERT_NE(store, nullptr);
  auto chair = store->GetPairwise("desk", "chair");
  EXPECT_EQ(chair.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(chair.status().message()), ::testing::HasSubstr("v0/desk/chair"));
  auto lamp = store->GetPairwise("desk", "lamp");
  ASSERT_TRUE(lamp.ok() && *lamp);  // the damage stays local
  EXPECT_EQ(store->GetModel("desk").status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(store->Stats().status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace hl::store
