// The scheduler's worker registry alone, on a fake clock: round-robin choice over credits,
// credits capped, silence after the heartbeat timeout, leases and their expiry, disconnection and
// the rejected-results limit.
#include "coordinator/worker_registry.h"

#include <memory>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/coordinator/fake_clock.h"

namespace hl::coordinator {
namespace {

namespace v1 = ::hyperlayout::v1;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

class CountingLink final : public WorkerLink {
 public:
  void Send(v1::CoordinatorMessage message) override { sent.push_back(std::move(message)); }
  void Close() override { closed = true; }
  std::vector<v1::CoordinatorMessage> sent;
  bool closed = false;
};

class WorkerRegistryTest : public ::testing::Test {
 protected:
  WorkerRegistryTest()
      : registry_({.lease = absl::Seconds(10), .heartbeat_timeout = absl::Seconds(2)}, &clock_) {}

  Worker& Connect(WorkerId id, int credits, int window = WorkerRegistry::kMaxCredits) {
    return registry_.Connect(id, absl::StrCat("w", id), window, credits,
                             std::make_shared<CountingLink>());
  }

  // The ids NextWithCredit picks, one credit each, until no worker has one.
  std::vector<WorkerId> TakeAllCredits() {
    std::vector<WorkerId> picked;
    while (Worker* w = registry_.NextWithCredit()) {
      picked.push_back(w->id);
      registry_.Lease(*w, next_task_++, clock_.Now());
    }
    return picked;
  }

  FakeClock clock_;
  WorkerRegistry registry_;
  uint64_t next_task_ = 1;
};

TEST_F(WorkerRegistryTest, ChoosesRoundRobinInConnectionOrderOverCredits) {
  Connect(3, 2);
  Connect(1, 0);
  Connect(2, 3);
  EXPECT_THAT(TakeAllCredits(), ElementsAre(3, 2, 3, 2, 2));
  EXPECT_EQ(registry_.NextWithCredit(), nullptr);
  // The round robin goes on after the last worker chosen, not from the first.
  ASSERT_TRUE(registry_.AddCredits(3, 1));
  ASSERT_TRUE(registry_.AddCredits(1, 1));
  EXPECT_THAT(TakeAllCredits(), ElementsAre(3, 1));
  EXPECT_EQ(registry_.TasksHeldBy(2), 3);
  EXPECT_EQ(registry_.TasksHeldBy(3), 3);
}

TEST_F(WorkerRegistryTest, CreditsAreClampedAndCapped) {
  EXPECT_EQ(Connect(1, -4).credits, 0);
  EXPECT_EQ(Connect(2, WorkerRegistry::kMaxCredits + 5).credits, WorkerRegistry::kMaxCredits);
  ASSERT_TRUE(registry_.AddCredits(2, WorkerRegistry::kMaxCredits));
  EXPECT_EQ(registry_.Find(2)->credits, WorkerRegistry::kMaxCredits);
  ASSERT_TRUE(registry_.AddCredits(1, -3));
  EXPECT_EQ(registry_.Find(1)->credits, 0);
  EXPECT_FALSE(registry_.AddCredits(7, 1)) << "unknown worker";
}

TEST_F(WorkerRegistryTest, AWorkerNeverHasMoreTasksAndCreditsThanItsWindow) {
  EXPECT_EQ(Connect(1, 9, /*window=*/3).credits, 3) << "a hello granting more than it declared";
  EXPECT_EQ(Connect(2, 1, /*window=*/0).window, 1);
  registry_.Lease(*registry_.Find(1), 10, clock_.Now());
  registry_.Lease(*registry_.Find(1), 11, clock_.Now());
  // Holding 2 of its 3, it may have 1 credit, whatever it sends.
  ASSERT_TRUE(registry_.AddCredits(1, 1000));
  EXPECT_EQ(registry_.Find(1)->credits, 1);
  registry_.EndLease(1, 10);
  ASSERT_TRUE(registry_.AddCredits(1, 1));  // the credit its result returns
  EXPECT_EQ(registry_.Find(1)->credits, 2);
  EXPECT_EQ(registry_.TasksHeldBy(1), 1);
}

TEST_F(WorkerRegistryTest, AWorkerIsSilentPastTheHeartbeatTimeout) {
  Connect(1, 1);
  Connect(2, 1);
  Connect(3, 1);
  clock_.Advance(absl::Milliseconds(1500));
  v1::Heartbeat heartbeat;
  heartbeat.mutable_cache()->set_hits(5);
  registry_.Heartbeat(2, heartbeat);
  registry_.AddCredits(3, 0);  // any message counts as a sign of life
  clock_.Advance(absl::Milliseconds(500));
  EXPECT_THAT(registry_.Silent(clock_.Now()), IsEmpty()) << "exactly the timeout is not silence";
  clock_.Advance(absl::Milliseconds(1));
  EXPECT_THAT(registry_.Silent(clock_.Now()), ElementsAre(1));
  clock_.Advance(absl::Milliseconds(1500));
  registry_.Seen(3);
  EXPECT_THAT(registry_.Silent(clock_.Now()), ElementsAre(1, 2));
  EXPECT_EQ(registry_.Find(2)->cache.hits(), 5);
}

TEST_F(WorkerRegistryTest, LeasesExpireTheirDurationAfterAssignment) {
  registry_.Lease(Connect(1, 5), 8, clock_.Now());
  clock_.Advance(absl::Seconds(4));
  Worker& b = Connect(2, 5);
  registry_.Lease(b, 5, clock_.Now());
  registry_.Lease(b, 6, clock_.Now());
  EXPECT_EQ(registry_.Find(2)->credits, 3);
  clock_.Advance(absl::Seconds(6));
  EXPECT_THAT(registry_.ExpiredLeases(clock_.Now()), IsEmpty()) << "task 8 ends exactly now";
  clock_.Advance(absl::Seconds(1));
  EXPECT_THAT(registry_.ExpiredLeases(clock_.Now()), ElementsAre(8));
  registry_.EndLease(2, 6);
  clock_.Advance(absl::Seconds(4));
  EXPECT_THAT(registry_.ExpiredLeases(clock_.Now()), ElementsAre(5, 8));
  EXPECT_EQ(registry_.TasksHeldBy(2), 1);
  EXPECT_EQ(registry_.TasksHeldBy(9), -1);
}

TEST_F(WorkerRegistryTest, DisconnectHandsBackTheHeldTasksSorted) {
  Connect(2, 1);
  Worker& w = Connect(1, 5);  // valid until the next Connect
  for (uint64_t task : {9, 3, 7}) registry_.Lease(w, task, clock_.Now());
  std::vector<uint64_t> held;
  ASSERT_TRUE(registry_.Disconnect(1, &held));
  EXPECT_THAT(held, ElementsAre(3, 7, 9));
  EXPECT_FALSE(registry_.Disconnect(1, &held));
  EXPECT_EQ(registry_.Find(1), nullptr);
  EXPECT_EQ(registry_.NameOf(1), "?");
  EXPECT_THAT(registry_.order(), ElementsAre(2));
  EXPECT_EQ(registry_.size(), 1u);
  EXPECT_THAT(registry_.ExpiredLeases(clock_.Now() + absl::Hours(1)), IsEmpty());
}

TEST_F(WorkerRegistryTest, RejectedResultsReachTheLimitOnce) {
  Connect(1, 1);
  EXPECT_FALSE(registry_.Rejected(1, WorkerRegistry::kMaxRejections - 1));
  EXPECT_TRUE(registry_.Rejected(1, 1));
  EXPECT_FALSE(registry_.Rejected(4, 10)) << "unknown worker";
}

TEST_F(WorkerRegistryTest, SendsOnlyToConnectedWorkers) {
  auto link = std::make_shared<CountingLink>();
  registry_.Connect(1, "w1", 1, 1, link);
  registry_.Send(1, v1::CoordinatorMessage());
  registry_.Send(2, v1::CoordinatorMessage());
  EXPECT_EQ(link->sent.size(), 1u);
}

}  // namespace
}  // namespace hl::coordinator
