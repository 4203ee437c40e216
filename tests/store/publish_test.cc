#include "store/publish.h"

#include <cmath>

#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "store/prior_store.h"
#include "store/reference_import.h"
#include "tests/store/store_test_helpers.h"

namespace hl::store {
namespace {

using ::hl::store::testing::DeskChairLampModels;
using ::hl::store::testing::MakeChains;
using ::hl::store::testing::MakePairwise;
using ::hl::store::testing::MakeWall;
using ::testing::HasSubstr;

scene::ModelCatalog SmallCatalog() {
  scene::ModelCatalog catalog;
  for (scene::Model& m : DeskChairLampModels()) catalog.Add(std::move(m));
  return catalog;
}

TEST(PublishLearnedPriorsTest, WritesEverythingUnderANewVersionAndPublishesIt) {
  auto store = NewMemoryStore();
  priors::LearnedPriors learned;
  learned.pairwise = {MakePairwise("desk", "chair", 5, 1), MakePairwise("desk", "lamp", 2)};
  learned.chains = {MakeChains("desk", "chair"), MakeChains("desk", "lamp")};
  learned.wall = {MakeWall("desk", 3)};
  PublishOptions options;
  options.batch_entries = 2;  // several batches
  options.learn_params = "min_support=5";
  options.corpus_digest = "fnv1a64:abc";
  auto first = PublishLearnedPriors(*store, learned, SmallCatalog(), options);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->meta.version, 1u);
  EXPECT_EQ(first->models, 3u);
  EXPECT_EQ(first->pairwise, 2u);
  EXPECT_GE(first->batches, 4u);
  EXPECT_EQ(store->version(), 1u);
  auto meta = store->GetMeta();
  ASSERT_TRUE(meta.ok());
  EXPECT_EQ(meta->learn_params, "min_support=5");
  EXPECT_EQ(meta->corpus_digest, "fnv1a64:abc");

  priors::LearnedPriors second_run;
  second_run.pairwise = {MakePairwise("desk", "lamp", 4)};
  auto second = PublishLearnedPriors(*store, second_run, SmallCatalog(), options);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->meta.version, 2u);
  auto stats = store->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->pairwise, 1u);  // the first run's chair pair is not in version 2
  EXPECT_EQ(stats->wall, 0u);
  EXPECT_EQ(stats->models, 3u);
}

TEST(PublishLearnedPriorsTest, FailedRunLeavesThePreviousVersionServing) {
  auto store = NewMemoryStore();
  priors::LearnedPriors good;
  good.pairwise = {MakePairwise("desk", "chair", 5)};
  ASSERT_TRUE(PublishLearnedPriors(*store, good, SmallCatalog()).ok());
  priors::LearnedPriors bad = good;
  bad.pairwise[0].poses[0].x = std::nan("");
  auto result = PublishLearnedPriors(*store, bad, SmallCatalog());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(store->version(), 1u);
  // The next run does not reuse the failed run's version.
  auto next = PublishLearnedPriors(*store, good, SmallCatalog());
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(next->meta.version, 3u);
}

TEST(PublishLearnedPriorsTest, LearntCorpusRoundTripsThroughTheStore) {
  corpus::CorpusOptions corpus_options;
  corpus_options.rooms = 60;
  const corpus::Corpus corpus = corpus::GenerateCorpus(corpus_options);
  const priors::LearnedPriors learned = priors::LearnPriors(corpus.rooms, corpus.catalog, {});
  ASSERT_FALSE(learned.pairwise.empty());
  auto store = NewMemoryStore();
  auto published = PublishLearnedPriors(*store, learned, corpus.catalog);
  ASSERT_TRUE(published.ok()) << published.status();
  auto stats = store->Stats();
  ASSERT_TRUE(stats.ok());
  EXPECT_EQ(stats->models, corpus.catalog.size());
  EXPECT_EQ(stats->pairwise, learned.pairwise.size());
  EXPECT_EQ(stats->chains, learned.chains.size());
  EXPECT_EQ(stats->wall, learned.wall.size());
  for (const auto& p : learned.pairwise) {
    auto got = store->GetPairwise(p.dominant, p.secondary);
    ASSERT_TRUE(got.ok() && *got);
    EXPECT_EQ((*got)->poses, p.poses);
    EXPECT_EQ((*got)->samples_removed, p.samples_removed);
  }
}

TEST(ImportPriorsTest, KeepsEverySampleAndBuildsMissingChains) {
  auto store = NewMemoryStore();
  ImportInput input;
  input.pairwise = {MakePairwise("desk", "chair", 6), MakePairwise("desk", "lamp", 3)};
  input.pairwise_files = {"desk.json", "desk.json"};
  input.chains = {MakeChains("desk", "chair")};
  input.chains_files = {"desk-chair.json"};
  priors::HyperRelation h;
  h.key = {"desk", {"lamp", "chair"}};
  h.priors = {{0, 5}, {2, 1}};
  input.hyper = {h};
  auto report = ImportPriors(*store, SmallCatalog(), input, {});
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_TRUE(report->errors.empty());
  EXPECT_EQ(report->pairwise, 2u);
  EXPECT_EQ(report->samples_kept, 9u);
  EXPECT_EQ(report->samples_removed, 0u);
  EXPECT_EQ(report->chains_imported, 1u);
  EXPECT_EQ(report->chains_built, 1u);  // desk -> lamp had no chain file
  auto lamp_chains = store->GetChains("desk", "lamp");
  ASSERT_TRUE(lamp_chains.ok() && *lamp_chains);
  EXPECT_EQ((*lamp_chains)->chains.size(), 3u);  // one per prior
  auto chair_chains = store->GetChains("desk", "chair");
  ASSERT_TRUE(chair_chains.ok() && *chair_chains);
  EXPECT_EQ((*chair_chains)->chains, MakeChains("desk", "chair").chains);
  auto hyper = store->GetHyper(h.key);
  ASSERT_TRUE(hyper.ok() && *hyper);
  EXPECT_EQ((*hyper)->priors, (std::vector<std::vector<uint32_t>>{{5, 0}, {1, 2}}));
}

TEST(ImportPriorsTest, BadEntriesAreSkippedNamingFileAndEntry) {
  auto store = NewMemoryStore();
  ImportInput input;
  input.pairwise = {MakePairwise("desk", "chair", 4), MakePairwise("desk", "sofa", 2)};
  input.pairwise_files = {"desk.json", "desk.json"};
  priors::PatternChains unknown{"desk", "ghost", {{0}}, {}};
  priors::PatternChains out_of_range{"desk", "chair", {{0, 9}}, {}};
  input.chains = {unknown, out_of_range};
  input.chains_files = {"desk-ghost.json", "desk-chair.json"};
  auto report = ImportPriors(*store, SmallCatalog(), input, {});
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->skipped, 3u);
  ASSERT_EQ(report->errors.size(), 3u);
  EXPECT_THAT(std::string(report->errors[0].message()),
              HasSubstr("file 'desk.json': entry 'sofa'"));
  EXPECT_THAT(std::string(report->errors[1].message()),
              HasSubstr("file 'desk-ghost.json': model 'ghost'"));
  EXPECT_THAT(std::string(report->errors[2].message()),
              HasSubstr("file 'desk-chair.json': chains[0][1]"));
  EXPECT_EQ(report->pairwise, 1u);  // the rest went in
  auto chair = store->GetPairwise("desk", "chair");
  ASSERT_TRUE(chair.ok() && *chair);
  EXPECT_EQ(store->version(), report->meta.version);
}

TEST(ImportPriorsTest, DenoiseRemovesOutliersAndReindexesChains) {
  auto store = NewMemoryStore();
  priors::PairwisePriors pair;
  pair.dominant = "desk";
  pair.secondary = "chair";
  // A tight cluster of 40 samples and one far outlier at index 20.
  for (int i = 0; i < 41; ++i) {
    const double jitter = 0.001 * (i % 7);
    pair.poses.push_back(i == 20 ? priors::RelativePose{3.0, 0, 3.0, 1.5}
                                 : priors::RelativePose{jitter, 0, -0.6 + jitter, 0});
  }
  ImportInput input;
  input.pairwise = {pair};
  input.chains = {priors::PatternChains{"desk", "chair", {{19, 20, 21}}, {}}};
  ImportOptions options;
  options.denoise = true;
  auto report = ImportPriors(*store, SmallCatalog(), input, options);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->samples_removed, 1u);
  auto stored = store->GetPairwise("desk", "chair");
  ASSERT_TRUE(stored.ok() && *stored);
  EXPECT_EQ((*stored)->poses.size(), 40u);
  EXPECT_EQ((*stored)->samples_removed, 1u);
  auto chains = store->GetChains("desk", "chair");
  ASSERT_TRUE(chains.ok() && *chains);
  EXPECT_EQ((*chains)->chains, (std::vector<std::vector<uint32_t>>{{19, 20}}));  // 21 became 20
}

}  // namespace
}  // namespace hl::store
