// The scheduler's task queue alone: task ids, the ready queue and its stale ids, a job's open
// shard filling into shard tasks and flushed, and the halving of a job's last shards.
#include "coordinator/task_queue.h"

#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

// The ids PopReady hands out until the ready queue is empty (0 for a stale id).
std::vector<uint64_t> DrainReady(TaskQueue& queue) {
  std::vector<uint64_t> ids;
  while (!queue.ready_empty()) {
    const Task* task = queue.PopReady();
    ids.push_back(task == nullptr ? 0 : task->id);
  }
  return ids;
}

TEST(TaskQueueTest, IdsFollowCreationAndFrontTasksAreReadyFirst) {
  TaskQueue queue;
  EXPECT_EQ(queue.Add(TaskKind::kNoop, "", {}, /*front=*/false).id, 1u);
  EXPECT_EQ(queue.Add(TaskKind::kNoop, "", {}, /*front=*/false).id, 2u);
  EXPECT_EQ(queue.Add(TaskKind::kHyper, "", {}, /*front=*/true).id, 3u);
  EXPECT_EQ(queue.ready_size(), 3u);
  EXPECT_THAT(DrainReady(queue), ElementsAre(3, 1, 2));
  EXPECT_EQ(queue.size(), 3u) << "popping a task does not forget it";
}

TEST(TaskQueueTest, PopReadySkipsIdsOfTasksGoneOrAssigned) {
  TaskQueue queue;
  for (int i = 0; i < 4; ++i) queue.Add(TaskKind::kNoop, "", {}, /*front=*/false);
  queue.Erase(2);
  queue.Find(3)->worker = 9;  // assigned: its id in the queue is stale
  EXPECT_THAT(DrainReady(queue), ElementsAre(1, 0, 0, 4));
  EXPECT_EQ(queue.Find(2), nullptr);
  EXPECT_EQ(queue.size(), 3u);
}

TEST(TaskQueueTest, FullShardsBecomeTasksAndAFlushTakesTheRest) {
  TaskQueue queue;
  const std::vector<uint64_t> full = queue.AddUnits("a", {0, 1, 2, 3, 4}, 2, /*flush=*/false);
  ASSERT_THAT(full, ElementsAre(1, 2));
  EXPECT_THAT(queue.Find(1)->units, ElementsAre(0, 1));
  EXPECT_THAT(queue.Find(2)->units, ElementsAre(2, 3));
  EXPECT_EQ(queue.Find(1)->kind, TaskKind::kShard);
  EXPECT_EQ(queue.Find(1)->job_id, "a");
  EXPECT_EQ(queue.open_units("a"), 1u);

  // Another job's shard fills apart.
  EXPECT_THAT(queue.AddUnits("b", {0}, 2, /*flush=*/false), IsEmpty());
  EXPECT_THAT(queue.FlushOpenShard("a", 2, /*all=*/false), IsEmpty());
  EXPECT_THAT(queue.AddUnits("a", {5}, 2, /*flush=*/false), ElementsAre(3));
  EXPECT_THAT(queue.Find(3)->units, ElementsAre(4, 5));
  EXPECT_THAT(queue.AddUnits("a", {6, 7, 8}, 2, /*flush=*/true), ElementsAre(4, 5));
  EXPECT_THAT(queue.Find(5)->units, ElementsAre(8));
  EXPECT_EQ(queue.open_units("a"), 0u);
  EXPECT_EQ(queue.open_units("b"), 1u);
  EXPECT_THAT(queue.FlushOpenShard("b", 2, /*all=*/true), ElementsAre(6));
  EXPECT_THAT(DrainReady(queue), ElementsAre(1, 2, 3, 4, 5, 6));
}

TEST(TaskQueueTest, DroppedOpenShardMakesNoTask) {
  TaskQueue queue;
  queue.AddUnits("a", {0, 1, 2}, 4, /*flush=*/false);
  EXPECT_EQ(queue.open_units("a"), 3u);
  queue.DropOpenShard("a");
  EXPECT_EQ(queue.open_units("a"), 0u);
  EXPECT_THAT(queue.FlushOpenShard("a", 4, /*all=*/true), IsEmpty());
  EXPECT_EQ(queue.size(), 0u);
}

TEST(TaskQueueTest, SplitsASealedJobsLastShardWhileWorkersOutnumberReadyTasks) {
  TaskQueue queue;
  queue.AddUnits("a", {0, 1, 2, 3, 4}, 5, /*flush=*/false);  // task 1
  ASSERT_EQ(queue.PopReady()->id, 1u);
  EXPECT_EQ(queue.SplitAtJobEnd(1, /*job_sealed=*/false, 4), 0u) << "more rooms may come";
  EXPECT_EQ(queue.SplitAtJobEnd(1, /*job_sealed=*/true, 0), 0u) << "no fewer ready than workers";
  const uint64_t rest = queue.SplitAtJobEnd(1, /*job_sealed=*/true, 4);
  ASSERT_EQ(rest, 2u);
  EXPECT_THAT(queue.Find(1)->units, ElementsAre(0, 1));
  EXPECT_THAT(queue.Find(2)->units, ElementsAre(2, 3, 4));
  EXPECT_EQ(queue.Find(2)->job_id, "a");
  // The second half is next out, and is halved in turn.
  ASSERT_EQ(queue.PopReady()->id, 2u);
  EXPECT_EQ(queue.SplitAtJobEnd(2, true, 4), 3u);
  EXPECT_THAT(queue.Find(2)->units, ElementsAre(2));
  EXPECT_EQ(queue.SplitAtJobEnd(2, true, 4), 0u) << "one unit is not split";
}

TEST(TaskQueueTest, KeepsReassignedAndNonShardTasksWhole) {
  TaskQueue queue;
  queue.AddUnits("a", {0, 1, 2, 3}, 4, /*flush=*/false);
  queue.Find(1)->attempt = 2;
  queue.Add(TaskKind::kHyper, "", {0, 1}, /*front=*/false);
  queue.PopReady();
  queue.PopReady();
  EXPECT_EQ(queue.SplitAtJobEnd(1, true, 4), 0u);
  EXPECT_EQ(queue.SplitAtJobEnd(2, true, 4), 0u);
  EXPECT_EQ(queue.SplitAtJobEnd(99, true, 4), 0u);
  EXPECT_EQ(queue.size(), 2u);
}

}  // namespace
}  // namespace hl::coordinator
