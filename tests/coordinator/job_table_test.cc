// The scheduler's job table alone: job numbering, paging by owner in creation order, active jobs,
// what a finished job keeps, and which finished jobs are due under the retention period.
#include "coordinator/job_table.h"

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

namespace v1 = ::hyperlayout::v1;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

std::unique_ptr<Job> MakeJob(const std::string& id, const std::string& owner = "",
                             v1::JobState state = v1::JOB_RUNNING) {
  auto job = std::make_unique<Job>();
  job->id = id;
  job->owner = owner;
  job->state = state;
  job->log = std::make_shared<JobEventLog>();
  return job;
}

// Finishes unfinished job `id` of `table` at `finished_ms`.
const FinishedJob& FinishJob(JobTable& table, const std::string& id, int64_t finished_ms,
                             v1::JobState state = v1::JOB_DONE) {
  Job* job = table.Find(id);
  job->state = state;
  job->finished_unix_ms = finished_ms;
  table.Finish(*job, nullptr);
  return *table.FindFinished(id);
}

TEST(JobTableTest, NumbersNewJobsSkippingIdsInUse) {
  JobTable table;
  table.Add(MakeJob("job-2"), /*listed=*/true);
  absl::StatusOr<std::string> first = table.NewId("", /*ephemeral=*/false);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(*first, "job-1");
  table.Add(MakeJob(*first), /*listed=*/true);
  // job-2 is taken; the numbers are one sequence for both kinds of job.
  EXPECT_EQ(*table.NewId("", /*ephemeral=*/false), "job-3");
  EXPECT_EQ(*table.NewId("", /*ephemeral=*/true), "unary-4");
}

TEST(JobTableTest, RefusesARequestedIdInUseOrUnfitForJournalKeys) {
  JobTable table;
  table.Add(MakeJob("nightly"), /*listed=*/true);
  EXPECT_TRUE(absl::IsAlreadyExists(table.NewId("nightly", false).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(table.NewId("a/b", false).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(table.NewId(std::string(129, 'x'), false).status()));
  absl::StatusOr<std::string> free = table.NewId("nightly.2:a_b-c", false);
  ASSERT_TRUE(free.ok());
  EXPECT_EQ(*free, "nightly.2:a_b-c");
}

TEST(JobTableTest, PagesByOwnerInCreationOrder) {
  JobTable table;
  for (int i = 0; i < 5; ++i) {
    table.Add(MakeJob(absl::StrCat("j", i), i % 2 == 0 ? "ann" : "bob"), /*listed=*/true);
  }
  table.Add(MakeJob("unary", "ann"), /*listed=*/false);  // ephemeral: never listed
  // Places count from 1 in creation order: j0 is at 1, j4 at 5.
  EXPECT_EQ(table.Find("j4")->listing, 5u);
  EXPECT_EQ(table.Find("unary")->listing, 0u);

  uint64_t next = 99;
  EXPECT_THAT(table.Page("ann", 0, 2, &next), ElementsAre("j0", "j2"));
  EXPECT_EQ(next, 5u);  // where ann's next job stands
  EXPECT_THAT(table.Page("ann", next, 2, &next), ElementsAre("j4"));
  EXPECT_EQ(next, 0u);
  EXPECT_THAT(table.Page("bob", 0, 10, &next), ElementsAre("j1", "j3"));
  EXPECT_EQ(next, 0u);
  EXPECT_THAT(table.Page("", 2, 3, &next), ElementsAre("j1", "j2", "j3"));
  EXPECT_EQ(next, 5u);
  EXPECT_THAT(table.Page("cy", 0, 10, &next), IsEmpty());
  EXPECT_THAT(table.order(), ElementsAre("j0", "j1", "j2", "j3", "j4"));
  EXPECT_NE(table.Find("unary"), nullptr);
}

// A page goes on where the last one ended while jobs leave under retention (and the creation
// order lets go of them), and an id taken again by a new job is listed once, at its new place.
TEST(JobTableTest, PagesGoOnWhereTheyEndedWhileJobsLeave) {
  JobTable table;
  for (int i = 0; i < 6; ++i) {
    table.Add(MakeJob(absl::StrCat("j", i), "ann"), true);
    FinishJob(table, absl::StrCat("j", i), 1);
  }
  uint64_t next = 0;
  EXPECT_THAT(table.Page("ann", 0, 2, &next), ElementsAre("j0", "j1"));
  const uint64_t token = next;  // j2's place
  table.Forget({"j1", "j2"});
  EXPECT_THAT(table.Page("ann", token, 2, &next), ElementsAre("j3", "j4"));
  table.Add(MakeJob("j2", "ann"), true);  // the id again, a new job
  EXPECT_THAT(table.Page("ann", 0, 10, &next), ElementsAre("j0", "j3", "j4", "j5", "j2"));
  EXPECT_THAT(table.Page("", 0, 10, &next), ElementsAre("j0", "j3", "j4", "j5", "j2"));
  // Forgetting more than half of the order compacts it; places and pages stay as they were.
  table.Forget({"j0", "j3", "j4"});
  EXPECT_THAT(table.order(), ElementsAre("j5", "j2"));
  EXPECT_THAT(table.Page("ann", token, 1, &next), ElementsAre("j5"));
  EXPECT_EQ(next, table.Find("j2")->listing);
  EXPECT_THAT(table.Page("ann", next, 1, &next), ElementsAre("j2"));
  EXPECT_EQ(next, 0u);
}

TEST(JobTableTest, ActiveJobsCountsTheOwnersUnfinishedListedJobs) {
  JobTable table;
  table.Add(MakeJob("a", "ann", v1::JOB_RECEIVING), true);
  table.Add(MakeJob("b", "ann", v1::JOB_RUNNING), true);
  table.Add(MakeJob("c", "ann", v1::JOB_DONE), true);
  table.Add(MakeJob("d", "ann", v1::JOB_CANCELLED), true);
  table.Add(MakeJob("e", "bob", v1::JOB_RUNNING), true);
  auto ephemeral = MakeJob("f", "ann", v1::JOB_RUNNING);
  ephemeral->ephemeral = true;
  table.Add(std::move(ephemeral), false);
  EXPECT_EQ(table.ActiveJobs("ann"), 2);
  EXPECT_EQ(table.ActiveJobs("bob"), 1);
  EXPECT_EQ(table.ActiveJobs("cy"), 0);
}

TEST(JobTableTest, AFinishedJobKeepsItsOwnerStateAndFinishTimeOnly) {
  JobTable table;
  Job& job = table.Add(MakeJob("a", "ann"), true);
  table.Add(MakeJob("b", "bob"), true);
  job.units.resize(4);
  job.tasks = {7, 8};
  std::shared_ptr<JobEventLog> reader = job.log;  // a client streaming its events
  const FinishedJob& finished = FinishJob(table, "a", 5, v1::JOB_CANCELLED);
  EXPECT_EQ(table.Find("a"), nullptr) << "the job left memory";
  EXPECT_EQ(table.FindFinished("b"), nullptr);
  EXPECT_EQ(table.OwnerOf(finished), "ann");
  EXPECT_EQ(finished.state, v1::JOB_CANCELLED);
  EXPECT_EQ(finished.finished_unix_ms, 5);
  EXPECT_EQ(table.HeldOf("a"), nullptr);
  EXPECT_EQ(table.LogOf("a"), reader) << "the reader's log is found again while it reads";
  reader.reset();
  EXPECT_EQ(table.LogOf("a"), nullptr);
  EXPECT_EQ(table.size(), 2u);
  EXPECT_EQ(table.unfinished(), 1u);
  EXPECT_EQ(table.ActiveJobs("ann"), 0);
  // Still listed in creation order and its id still taken.
  uint64_t next = 0;
  EXPECT_THAT(table.Page("ann", 0, 10, &next), ElementsAre("a"));
  EXPECT_THAT(table.Page("", 0, 10, &next), ElementsAre("a", "b"));
  EXPECT_TRUE(absl::IsAlreadyExists(table.NewId("a", false).status()));
  // Only a finished job holding a record the journal lacks is to be written again.
  EXPECT_THAT(table.Unwritten(), IsEmpty());
  auto held = std::make_unique<FinishedJob::Held>();
  held->unwritten = std::make_unique<v1::JobRecord>();
  table.Finish(*table.Find("b"), std::move(held));
  ASSERT_THAT(table.Unwritten(), ::testing::SizeIs(1));
  EXPECT_EQ(table.Unwritten()[0].first, "b");
  EXPECT_EQ(table.Unwritten()[0].second, table.HeldOf("b"));
  table.DropHeld("b");
  EXPECT_THAT(table.Unwritten(), IsEmpty());
  EXPECT_THAT(table.Unfinished(), IsEmpty());
}

TEST(JobTableTest, DueForExpiryInFinishOrderOnceASecond) {
  JobTable table;
  const absl::Time now = absl::FromUnixSeconds(1'000'000);
  const absl::Duration retain = absl::Hours(1);
  const int64_t old_ms = absl::ToUnixMillis(now - absl::Hours(2));
  for (const char* id : {"late", "recent", "running", "early", "read"})
    table.Add(MakeJob(id), true);
  // A client streaming this job's events holds its log: it waits for the reader.
  std::shared_ptr<JobEventLog> reader = table.Find("read")->log;
  FinishJob(table, "late", old_ms + 1);
  FinishJob(table, "recent", absl::ToUnixMillis(now - absl::Minutes(10)));
  FinishJob(table, "early", old_ms);  // the clock stepped back
  FinishJob(table, "read", old_ms);

  EXPECT_THAT(table.DueForExpiry(now, absl::ZeroDuration()), IsEmpty()) << "zero keeps every job";
  EXPECT_THAT(table.DueForExpiry(now, retain), ElementsAre("early", "late"));
  EXPECT_THAT(table.DueForExpiry(now + absl::Milliseconds(999), retain), IsEmpty());
  reader.reset();
  EXPECT_THAT(table.DueForExpiry(now + absl::Seconds(1), retain),
              ElementsAre("early", "read", "late"));

  table.Forget({"late", "read"});
  EXPECT_EQ(table.FindFinished("late"), nullptr);
  EXPECT_EQ(table.size(), 3u);
  uint64_t next = 0;
  EXPECT_THAT(table.Page("", 0, 10, &next), ElementsAre("recent", "running", "early"));
  EXPECT_THAT(table.DueForExpiry(now + absl::Seconds(2), retain), ElementsAre("early"));
  // The creation order lets go of forgotten ids once they are half of it.
  table.Forget({"early"});
  EXPECT_THAT(table.order(), ElementsAre("recent", "running"));
  // A new job may take a forgotten id; the old one's finish time does not expire it.
  table.Add(MakeJob("late"), true);
  FinishJob(table, "late", absl::ToUnixMillis(now));
  EXPECT_THAT(table.DueForExpiry(now + absl::Seconds(3), retain), IsEmpty());
}

TEST(JobTableTest, JobsRecoveredFinishedExpireInFinishOrder) {
  JobTable table;
  const absl::Time now = absl::FromUnixSeconds(1'000'000);
  for (const auto& [id, ms] : {std::pair{"b", 30}, {"a", 10}, {"c", 20}}) {
    table.AddFinished(id, "ann", v1::JOB_DONE, ms);
  }
  EXPECT_THAT(table.order(), ElementsAre("b", "a", "c"));
  EXPECT_THAT(table.DueForExpiry(now, absl::Hours(1)), ElementsAre("a", "c", "b"));
  EXPECT_EQ(table.Find("a"), nullptr);
  ASSERT_NE(table.FindFinished("a"), nullptr);
  EXPECT_EQ(table.OwnerOf(*table.FindFinished("a")), "ann");
}

TEST(JobTableTest, CheckJobOptionsNamesTheFieldOutOfRange) {
  v1::JobOptions options;
  EXPECT_TRUE(CheckJobOptions("a", options).ok());
  options.set_layouts_per_room(kMaxLayoutsPerRoom + 1);
  EXPECT_THAT(std::string(CheckJobOptions("a", options).message()),
              ::testing::HasSubstr("options.layouts_per_room"));
  options.set_layouts_per_room(2);
  options.set_max_attempts(-1);
  EXPECT_THAT(std::string(CheckJobOptions("a", options).message()),
              ::testing::HasSubstr("options.max_attempts"));
  options.set_max_attempts(0);
  options.set_shard_size(kMaxShardSize + 1);
  EXPECT_THAT(std::string(CheckJobOptions("a", options).message()),
              ::testing::HasSubstr("options.shard_size"));
  options.set_shard_size(0);
  options.mutable_layout()->set_wall_gap_m(std::numeric_limits<double>::infinity());
  EXPECT_THAT(std::string(CheckJobOptions("a", options).message()),
              ::testing::HasSubstr("options.layout.wall_gap_m"));
}

}  // namespace
}  // namespace hl::coordinator
