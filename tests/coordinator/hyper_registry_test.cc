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
  for (const auto& record : {done, failed, stale}) registry.Restore(record, 7);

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

}  // namespace
}  // namespace hl::coordinator
