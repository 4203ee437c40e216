// The scheduler's job table alone: job numbering, paging by owner in creation order, active jobs,
// the release of a finished job, and which finished jobs are due under the retention period.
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

std::vector<std::string> IdsOf(const std::vector<const Job*>& jobs) {
  std::vector<std::string> ids;
  for (const Job* job : jobs) ids.push_back(job->id);
  return ids;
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

  size_t next = 99;
  EXPECT_THAT(IdsOf(table.Page("ann", 0, 2, &next)), ElementsAre("j0", "j2"));
  EXPECT_EQ(next, 4u);  // where ann's next job stands
  EXPECT_THAT(IdsOf(table.Page("ann", next, 2, &next)), ElementsAre("j4"));
  EXPECT_EQ(next, 0u);
  EXPECT_THAT(IdsOf(table.Page("bob", 0, 10, &next)), ElementsAre("j1", "j3"));
  EXPECT_EQ(next, 0u);
  EXPECT_THAT(IdsOf(table.Page("", 1, 3, &next)), ElementsAre("j1", "j2", "j3"));
  EXPECT_EQ(next, 4u);
  EXPECT_THAT(table.order(), ElementsAre("j0", "j1", "j2", "j3", "j4"));
  EXPECT_NE(table.Find("unary"), nullptr);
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

TEST(JobTableTest, ReleaseKeepsOnlyTheFinalStatus) {
  JobTable table;
  Job& job = table.Add(MakeJob("a", "ann", v1::JOB_DONE), true);
  job.units.resize(4);
  job.done = 3;
  job.failed = 1;
  job.tasks = {7, 8};
  job.rooms = 4;
  job.finished_unix_ms = 5;
  const v1::JobStatus before = job.Status();
  JobTable::Release(job);
  EXPECT_TRUE(job.released);
  EXPECT_THAT(job.units, IsEmpty());
  EXPECT_THAT(job.tasks, IsEmpty());
  // What clients see and the journal records did not change, though the units are gone.
  EXPECT_EQ(job.Status().SerializeAsString(), before.SerializeAsString());
  EXPECT_EQ(job.Status().progress().units_total(), 4);
  EXPECT_EQ(job.Record(7).final_status().SerializeAsString(), before.SerializeAsString());
  EXPECT_EQ(job.Record(7).prior_version(), 7u);
}

TEST(JobTableTest, DueForExpiryInCreationOrderOnceASecond) {
  JobTable table;
  const absl::Time now = absl::FromUnixSeconds(1'000'000);
  const absl::Duration retain = absl::Hours(1);
  const int64_t old_ms = absl::ToUnixMillis(now - absl::Hours(2));
  auto finished = [&](const std::string& id, int64_t finished_ms) {
    auto job = MakeJob(id, "", v1::JOB_DONE);
    job->finished_unix_ms = finished_ms;
    table.Add(std::move(job), true);
  };
  finished("late", old_ms + 1);
  finished("recent", absl::ToUnixMillis(now - absl::Minutes(10)));
  table.Add(MakeJob("running"), true);
  finished("early", old_ms);
  finished("read", old_ms);
  // A client streaming this job's events holds its log: it waits for the reader.
  std::shared_ptr<JobEventLog> reader = table.Find("read")->log;

  EXPECT_THAT(table.DueForExpiry(now, absl::ZeroDuration()), IsEmpty()) << "zero keeps every job";
  EXPECT_THAT(table.DueForExpiry(now, retain), ElementsAre("late", "early"));
  EXPECT_THAT(table.DueForExpiry(now + absl::Milliseconds(999), retain), IsEmpty());
  reader.reset();
  EXPECT_THAT(table.DueForExpiry(now + absl::Seconds(1), retain),
              ElementsAre("late", "early", "read"));

  table.Forget({"late", "read"});
  EXPECT_EQ(table.Find("late"), nullptr);
  EXPECT_THAT(table.order(), ElementsAre("recent", "running", "early"));
  EXPECT_EQ(table.size(), 3u);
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
