// The scheduler's hyper-relation generations alone: one per key and prior version, their
// attempts and outcome, waiters released once, and what recovery restores from the journal.
#include "coordinator/hyper_registry.h"

#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::Pair;

TEST(HyperTaskRegistryTest, OneGenerationPerKeyAndPriorVersion) {
  HyperTaskRegistry registry;
  const priors::HyperKey sofa = priors::HyperKey::Make("sofa", {"table", "lamp"});
  bool created = false;
  HyperTask& first = registry.Need(sofa, 7, &created);
  EXPECT_TRUE(created);
  EXPECT_EQ(first.key, sofa);
  EXPECT_EQ(first.state, HyperState::kPending);
  first.attempts = 2;
  // The same key (secondaries in any order) under the same version: the same generation.
  EXPECT_EQ(registry.Need(priors::HyperKey::Make("sofa", {"lamp", "table"}), 7, &created).attempts,
            2);
  EXPECT_FALSE(created);
  registry.Need(sofa, 8, &created);
  EXPECT_TRUE(created) << "a new prior version generates again";
  registry.Need(priors::HyperKey::Make("bed", {}), 7, &created);
  EXPECT_TRUE(created);
  EXPECT_EQ(registry.size(), 3u);
  const HyperTask* found = registry.Find(HyperTaskRegistry::EntryKey(7, sofa.Encode()));
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->attempts, 2);
  EXPECT_EQ(registry.Find(HyperTaskRegistry::EntryKey(9, sofa.Encode())), nullptr);
}

TEST(HyperTaskRegistryTest, WaitersAreReleasedOnce) {
  HyperTask task;
  task.Wait("b", 4);
  task.Wait("a", 1);
  task.Wait("b", 2);
  EXPECT_THAT(task.WaitingJobs(), ElementsAre("a", "b"));
  task.End(/*ok=*/true, absl::OkStatus());
  EXPECT_EQ(task.state, HyperState::kDone);
  EXPECT_THAT(task.TakeWaiters(), ElementsAre(Pair("b", 4), Pair("a", 1), Pair("b", 2)));
  EXPECT_THAT(task.TakeWaiters(), IsEmpty());
  EXPECT_THAT(task.WaitingJobs(), IsEmpty());
}

TEST(HyperTaskRegistryTest, GivesUpAtTheMaxAttemptsSayingWhy) {
  HyperTask task;
  task.key = priors::HyperKey::Make("desk", {"chair"});
  EXPECT_FALSE(task.AssignmentFailed(3, "worker lost"));
  EXPECT_FALSE(task.AssignmentFailed(3, "lease expired"));
  EXPECT_EQ(task.state, HyperState::kPending);
  EXPECT_TRUE(task.AssignmentFailed(3, "worker lost"));
  EXPECT_EQ(task.attempts, 3);
  EXPECT_EQ(task.state, HyperState::kFailed);
  EXPECT_TRUE(absl::IsUnavailable(task.error));
  EXPECT_THAT(std::string(task.error.message()),
              ::testing::AllOf(::testing::HasSubstr("desk|chair"),
                               ::testing::HasSubstr("after 3 attempts (worker lost)")));
}

TEST(HyperTaskRegistryTest, AFailedGenerationKeepsItsError) {
  HyperTask task;
  task.End(/*ok=*/false, absl::NotFoundError("no pairwise prior"));
  EXPECT_EQ(task.state, HyperState::kFailed);
  EXPECT_TRUE(absl::IsNotFound(task.error));
}

TEST(HyperTaskRegistryTest, RestoresTheJournalsGenerationsOfThePriorVersion) {
  HyperTaskRegistry registry;
  hyperlayout::v1::HyperDoneRecord done;
  done.set_prior_version(7);
  done.set_key("sofa|lamp,table");
  done.set_ok(true);
  hyperlayout::v1::HyperDoneRecord failed;
  failed.set_prior_version(7);
  failed.set_key("bed|");
  failed.set_error("no prior");
  hyperlayout::v1::HyperDoneRecord stale = done;
  stale.set_prior_version(6);
  stale.set_key("desk|chair");
  EXPECT_THAT(registry.Restore(done, 7), IsEmpty());
  EXPECT_THAT(registry.Restore(failed, 7), IsEmpty());
  EXPECT_THAT(registry.Restore(stale, 7), ElementsAre(HyperRecordKey{6, "desk|chair"}))
      << "another version's record is to be deleted";

  EXPECT_EQ(registry.size(), 2u);
  bool created = true;
  HyperTask& sofa = registry.Need(priors::HyperKey::Make("sofa", {"table", "lamp"}), 7, &created);
  EXPECT_FALSE(created) << "restored under the key Need looks up";
  EXPECT_EQ(sofa.state, HyperState::kDone);
  HyperTask& bed = registry.Need(priors::HyperKey::Make("bed", {}), 7, &created);
  EXPECT_FALSE(created);
  EXPECT_EQ(bed.state, HyperState::kFailed);
  EXPECT_EQ(bed.error, absl::UnavailableError("no prior"));
  registry.Need(priors::HyperKey::Make("desk", {"chair"}), 7, &created);
  EXPECT_TRUE(created) << "another prior version's generation is not this one's";
}

// Ended generations are kept up to the bound, the oldest forgotten first (their journal records
// returned for deletion); a pending one is never forgotten, and a forgotten key is new again.
TEST(HyperTaskRegistryTest, KeepsTheLastEndedGenerationsAndForgetsTheOlder) {
  HyperTaskRegistry registry(/*max_ended=*/2);
  bool created = false;
  const priors::HyperKey pending = priors::HyperKey::Make("tv", {"sofa"});
  registry.Need(pending, 7, &created);
  std::vector<HyperRecordKey> forgotten;
  for (const char* dominant : {"a", "b", "c", "d"}) {
    const priors::HyperKey key = priors::HyperKey::Make(dominant, {"lamp"});
    registry.Need(key, 7, &created).End(/*ok=*/true, absl::OkStatus());
    for (HyperRecordKey& k : registry.Ended(HyperTaskRegistry::EntryKey(7, key.Encode())))
      forgotten.push_back(std::move(k));
  }
  EXPECT_THAT(forgotten, ElementsAre(HyperRecordKey{7, "a|lamp"}, HyperRecordKey{7, "b|lamp"}));
  EXPECT_EQ(registry.size(), 3u);  // c, d and the pending one
  ASSERT_NE(registry.Find(HyperTaskRegistry::EntryKey(7, pending.Encode())), nullptr);
  EXPECT_EQ(registry.Need(priors::HyperKey::Make("d", {"lamp"}), 7, &created).state,
            HyperState::kDone);
  EXPECT_FALSE(created);
  EXPECT_EQ(registry.Need(priors::HyperKey::Make("a", {"lamp"}), 7, &created).state,
            HyperState::kPending);
  EXPECT_TRUE(created) << "forgotten: generated again if a room still misses it";
  // Recovery keeps the bound too.
  HyperTaskRegistry restored(/*max_ended=*/1);
  hyperlayout::v1::HyperDoneRecord record;
  record.set_prior_version(7);
  record.set_ok(true);
  record.set_key("a|lamp");
  EXPECT_THAT(restored.Restore(record, 7), IsEmpty());
  record.set_key("b|lamp");
  EXPECT_THAT(restored.Restore(record, 7), ElementsAre(HyperRecordKey{7, "a|lamp"}));
  EXPECT_EQ(restored.size(), 1u);
}

}  // namespace
}  // namespace hl::coordinator
