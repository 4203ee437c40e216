// The scheduling state machine with a fake clock and fake worker links: credits, leases,
// heartbeats, re-assignment, max_attempts, dedupe by (room, layout index), one generation task per
// missing hyper-relation key, and recovery from the journal.
#include "coordinator/scheduler.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "coordinator/journal_families.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "tests/coordinator/fake_clock.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::coordinator {
namespace {

namespace v1 = ::hyperlayout::v1;
using ::testing::IsEmpty;
using ::testing::SizeIs;

// Records what the scheduler sends to one worker.
class FakeLink final : public WorkerLink {
 public:
  void Send(v1::CoordinatorMessage message) override {
    message_bytes.push_back(message.ByteSizeLong());
    for (const auto& t : message.tasks()) tasks.push_back(t);
    for (const auto& c : message.cancels()) cancels.push_back(c.task_id());
  }
  void Close() override { closed = true; }

  // Tasks received and not yet taken by the test.
  std::vector<v1::Task> Take() {
    std::vector<v1::Task> out;
    out.swap(tasks);
    return out;
  }

  std::vector<v1::Task> tasks;
  std::vector<uint64_t> cancels;
  std::vector<size_t> message_bytes;  // of each message sent
  bool closed = false;
};

// A 4 m square room with one object of each of `models`.
v1::SubmitRoom MakeRoom(const std::string& id, const std::vector<std::string>& models = {}) {
  v1::SubmitRoom room;
  room.mutable_room()->set_id(id);
  for (size_t i = 0; i < models.size(); ++i) {
    v1::Object* o = room.mutable_room()->add_objects();
    o->set_id(absl::StrCat("o", i));
    o->set_model_id(models[i]);
  }
  for (auto [x, z] : {std::pair{0.0, 0.0}, {4.0, 0.0}, {4.0, 4.0}, {0.0, 4.0}}) {
    auto* p = room.mutable_room()->add_shape();
    p->set_x(x);
    p->set_z(z);
  }
  return room;
}

EncodedRoom Encoded(v1::SubmitRoom room) { return EncodeRoom(&room); }

// A worker's answer to a shard task: a layout for every unit.
v1::TaskResult LayoutAll(const v1::Task& task, double crowding = 0.25) {
  v1::TaskResult result;
  result.set_task_id(task.task_id());
  for (const auto& unit : task.shard().units()) {
    auto* out = result.add_units();
    out->set_unit(unit.unit());
    v1::Room room;
    EXPECT_TRUE(room.ParseFromString(unit.room()));
    out->mutable_layout()->set_room_id(room.id());
    for (const v1::Object& o : room.objects()) {
      out->mutable_layout()->add_objects()->set_object_id(o.id());  // not placed
    }
    out->mutable_layout()->set_layout_index(unit.layout_index());
    out->mutable_layout()->set_seed(unit.seed());
    out->mutable_layout()->mutable_stats()->set_crowding(crowding);
    out->mutable_layout()->mutable_stats()->set_total_us(500);
  }
  return result;
}

v1::TaskResult MissingHyper(const v1::Task& task, const std::string& dominant,
                            const std::vector<std::string>& secondaries) {
  v1::TaskResult result;
  result.set_task_id(task.task_id());
  for (const auto& unit : task.shard().units()) {
    auto* out = result.add_units();
    out->set_unit(unit.unit());
    auto* key = out->add_missing_hyper();
    key->set_dominant(dominant);
    for (const auto& s : secondaries) key->add_secondaries(s);
  }
  return result;
}

// A journal in memory whose writes fail while `full` is set, as on a full disk (Resume fails too).
class FullDiskJournal final : public Journal {
 public:
  absl::Status PutJob(const v1::JobRecord& job) override {
    if (refuse_job_records) return absl::ResourceExhaustedError("journal: put: IO error: refused");
    return Write([&] { return memory_->PutJob(job); });
  }
  absl::Status PutRoom(absl::string_view job, int index, const v1::JournalRoom& room) override {
    return Write([&] { return memory_->PutRoom(job, index, room); });
  }
  absl::Status PutEvent(absl::string_view job, const v1::JobEvent& event) override {
    absl::Status s = Write([&] { return memory_->PutEvent(job, event); });
    if (s.ok()) sequences.push_back(event.sequence());
    return s;
  }
  absl::Status PutAttempts(absl::string_view job, int unit, int attempts) override {
    return Write([&] { return memory_->PutAttempts(job, unit, attempts); });
  }
  absl::Status PutHyperDone(const v1::HyperDoneRecord& record) override {
    return Write([&] { return memory_->PutHyperDone(record); });
  }
  absl::Status DeleteHyperDone(const std::vector<HyperRecordKey>& records) override {
    return Write([&] { return memory_->DeleteHyperDone(records); });
  }
  absl::Status DeleteJob(absl::string_view job) override {
    return Write([&] { return memory_->DeleteJob(job); });
  }
  absl::Status Resume() override {
    return Write([] { return absl::OkStatus(); });
  }
  absl::Status Scan(absl::string_view begin, absl::string_view end,
                    const EntryFn& entry) const override {
    return memory_->Scan(begin, end, entry);
  }

  bool full = false;
  bool refuse_job_records = false;  // only job records fail
  std::vector<uint64_t> sequences;  // of the events written

 private:
  absl::Status Write(const std::function<absl::Status()>& write) const {
    return full ? absl::ResourceExhaustedError("journal: put: IO error: No space left on device")
                : write();
  }
  std::unique_ptr<Journal> memory_ = NewMemoryJournal();
};

// A journal that records the key of every entry its reads visit.
class ReadRecordingJournal final : public Journal {
 public:
  explicit ReadRecordingJournal(std::unique_ptr<Journal> inner) : inner_(std::move(inner)) {}
  absl::Status PutJob(const v1::JobRecord& job) override { return inner_->PutJob(job); }
  absl::Status PutRoom(absl::string_view job, int index, const v1::JournalRoom& room) override {
    return inner_->PutRoom(job, index, room);
  }
  absl::Status PutEvent(absl::string_view job, const v1::JobEvent& event) override {
    return inner_->PutEvent(job, event);
  }
  absl::Status PutAttempts(absl::string_view job, int unit, int attempts) override {
    return inner_->PutAttempts(job, unit, attempts);
  }
  absl::Status PutHyperDone(const v1::HyperDoneRecord& record) override {
    return inner_->PutHyperDone(record);
  }
  absl::Status DeleteHyperDone(const std::vector<HyperRecordKey>& records) override {
    return inner_->DeleteHyperDone(records);
  }
  absl::Status DeleteJob(absl::string_view job) override { return inner_->DeleteJob(job); }
  absl::Status Scan(absl::string_view begin, absl::string_view end,
                    const EntryFn& entry) const override {
    return inner_->Scan(begin, end, [&](absl::string_view key, absl::string_view value) {
      keys_read.emplace_back(key);
      return entry(key, value);
    });
  }
  // Keys read that start with `prefix`.
  int ReadsOf(absl::string_view prefix) const {
    return static_cast<int>(std::count_if(keys_read.begin(), keys_read.end(), [&](const auto& k) {
      return absl::StartsWith(k, prefix);
    }));
  }

  mutable std::vector<std::string> keys_read;

 private:
  std::unique_ptr<Journal> inner_;
};

class SchedulerTest : public ::testing::Test {
 protected:
  void SetUp() override { Make(NewMemoryJournal()); }

  void Make(std::unique_ptr<Journal> journal) {
    journal_ = std::move(journal);
    options_.shard_size = 2;
    options_.max_attempts = 3;
    options_.lease = absl::Seconds(10);
    options_.heartbeat_timeout = absl::Seconds(2);
    scheduler_ = std::make_unique<Scheduler>(options_, &clock_, journal_.get(), nullptr);
    scheduler_->set_prior_version(7);
  }

  // This test's journal folder, in its scratch folder (removed when the test passes).
  static std::string FreshJournalDir() {
    return testing::ScratchDir(
               absl::StrCat("scheduler_journal_",
                            ::testing::UnitTest::GetInstance()->current_test_info()->name())) +
           "/journal";
  }

  // A fresh scheduler on the RocksDB journal in `dir`: a restart when one ran on it before.
  // (Call inside ASSERT_NO_FATAL_FAILURE.)
  void OpenJournal(const std::string& dir) {
    scheduler_.reset();
    journal_.reset();
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir);
    ASSERT_TRUE(journal.ok()) << journal.status();
    Make(*std::move(journal));
  }

  // Worker `id`, whose hello declares `slots` (and no prefetch), granting `credits`.
  FakeLink* Connect(WorkerId id, int credits, int slots = 64) {
    auto link = std::make_shared<FakeLink>();
    links_[id] = link;
    v1::WorkerHello hello;
    hello.set_worker_id(absl::StrCat("w", id));
    hello.set_slots(slots);
    scheduler_->WorkerConnected(id, hello, credits, link);
    return link.get();
  }

  // A sealed job of `rooms` rooms (MakeRoom, with `models`).
  std::string Submit(int rooms, int layouts = 1, const std::vector<std::string>& models = {}) {
    v1::JobOptions options;
    options.set_seed(5);
    options.set_layouts_per_room(layouts);
    absl::StatusOr<std::string> id = scheduler_->CreateJob(options);
    EXPECT_TRUE(id.ok()) << id.status();
    for (int i = 0; i < rooms; ++i) {
      EXPECT_TRUE(
          scheduler_
              ->AddRoom(*id, Encoded(MakeRoom(absl::StrCat("room", i), models)), absl::OkStatus())
              .ok());
    }
    EXPECT_TRUE(scheduler_->SealJob(*id).ok());
    return *id;
  }

  std::vector<v1::JobEvent> Events(const std::string& job) {
    absl::StatusOr<std::shared_ptr<JobEventLog>> log = scheduler_->EventLog(job);
    EXPECT_TRUE(log.ok());
    std::vector<v1::JobEvent> events;
    while (true) {  // a read stops where the journal meets the log's tail
      auto read = (*log)->Read(events.size() + 1, 1 << 20);
      EXPECT_TRUE(read.ok()) << read.status();
      if (!read.ok() || read->empty()) break;
      for (const auto& e : *read) events.push_back(*e);
    }
    return events;
  }

  // (room id, layout index) -> how many results it got.
  absl::flat_hash_map<std::string, int> ResultCounts(const std::string& job) {
    absl::flat_hash_map<std::string, int> counts;
    for (const auto& e : Events(job)) {
      if (e.has_room()) ++counts[absl::StrCat(e.room().room_id(), "#", e.room().layout_index())];
    }
    return counts;
  }

  // Answers every task the link holds with layouts, returning one credit each.
  void Complete(WorkerId id) {
    for (const auto& task : links_[id]->Take()) {
      scheduler_->WorkerResult(id, LayoutAll(task));
      scheduler_->WorkerCredits(id, 1);
    }
  }
  // Completes every task worker `id` gets until it gets none.
  void CompleteAll(WorkerId id) {
    while (!links_[id]->tasks.empty()) Complete(id);
  }

  FakeClock clock_;
  SchedulerOptions options_;
  std::unique_ptr<Journal> journal_;
  std::unique_ptr<Scheduler> scheduler_;
  absl::flat_hash_map<WorkerId, std::shared_ptr<FakeLink>> links_;
};

TEST_F(SchedulerTest, ShardsJobIntoTasksOfShardSizeUnits) {
  FakeLink* link = Connect(1, 10);
  Submit(5);
  std::vector<v1::Task> tasks = link->Take();
  ASSERT_THAT(tasks, SizeIs(3));  // 2 + 2 + 1 rooms
  EXPECT_EQ(tasks[0].shard().units_size(), 2);
  EXPECT_EQ(tasks[1].shard().units_size(), 2);
  EXPECT_EQ(tasks[2].shard().units_size(), 1);
  v1::Room first;
  ASSERT_TRUE(first.ParseFromString(tasks[0].shard().units(0).room()));
  EXPECT_EQ(first.id(), "room0");
}

// Each unit carries its room: a shard of a 3 MB room laid out 16 times would be a 48 MB task, past
// what one gRPC message takes (64 MB with the rest of the message). Tasks stop at kMaxTaskBytes
// (the rest of the shard is a task of its own) and messages at kMaxWorkerMessageBytes; every
// unit goes out once.
TEST_F(SchedulerTest, ShardsOfLargeRoomsAreCutToBoundedTasksAndMessages) {
  FakeLink* link = Connect(1, 100);
  v1::JobOptions options;
  options.set_shard_size(16);
  options.set_layouts_per_room(16);
  absl::StatusOr<std::string> job = scheduler_->CreateJob(options);
  ASSERT_TRUE(job.ok());
  v1::SubmitRoom big = MakeRoom("big");
  for (int i = 0; i < 300; ++i) {
    v1::Object* o = big.mutable_room()->add_objects();
    o->set_id(absl::StrCat(i, "-", std::string(10000, 'x')));
    o->set_model_id("m");
  }
  const size_t room_bytes = big.room().ByteSizeLong();
  ASSERT_GT(room_bytes, size_t{3000000});
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(big), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  std::vector<v1::Task> tasks = link->Take();
  std::multiset<int> units;
  for (const v1::Task& t : tasks) {
    size_t bytes = 0;
    for (const auto& u : t.shard().units()) {
      bytes += u.room().size();
      units.insert(u.unit());
    }
    EXPECT_LE(bytes, kMaxTaskBytes + room_bytes);
  }
  EXPECT_GT(tasks.size(), 1u);
  ASSERT_EQ(units.size(), 16u);
  for (int u = 0; u < 16; ++u) EXPECT_EQ(units.count(u), 1u) << u;
  for (size_t bytes : link->message_bytes) EXPECT_LE(bytes, kMaxWorkerMessageBytes);
}

// LayoutRoom's layout k is laid out alone: one unit, with the seed and index the k-th layout of a
// job of the room has, and its result numbered k (before, the k layouts before it ran too).
TEST_F(SchedulerTest, AnEphemeralJobFromLayoutKLaysOutThatOneAlone) {
  FakeLink* link = Connect(1, 100);
  v1::JobOptions four;
  four.set_seed(9);
  four.set_layouts_per_room(4);
  four.set_shard_size(8);
  absl::StatusOr<std::string> job = scheduler_->CreateJob(four);
  ASSERT_TRUE(job.ok());
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(MakeRoom("r")), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  uint64_t third_seed = 0;
  for (const v1::Task& t : link->Take()) {
    for (const auto& u : t.shard().units()) {
      if (u.layout_index() == 3) third_seed = u.seed();
    }
  }
  ASSERT_NE(third_seed, 0u);

  v1::JobOptions one;
  one.set_seed(9);
  std::vector<v1::RoomResult> results;
  absl::StatusOr<std::string> ephemeral = scheduler_->CreateEphemeralJob(
      one, [&](const v1::RoomResult& r) { results.push_back(r); }, /*first_layout=*/3);
  ASSERT_TRUE(ephemeral.ok());
  ASSERT_TRUE(scheduler_->AddRoom(*ephemeral, Encoded(MakeRoom("r")), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_->SealJob(*ephemeral).ok());
  std::vector<v1::Task> tasks = link->Take();
  ASSERT_THAT(tasks, SizeIs(1));
  ASSERT_EQ(tasks[0].shard().units_size(), 1);
  EXPECT_EQ(tasks[0].shard().units(0).layout_index(), 3);
  EXPECT_EQ(tasks[0].shard().units(0).seed(), third_seed);
  scheduler_->WorkerResult(1, LayoutAll(tasks[0]));
  ASSERT_THAT(results, SizeIs(1));
  EXPECT_EQ(results[0].layout_index(), 3);
  EXPECT_FALSE(results[0].has_error()) << results[0].error().message();
}

TEST_F(SchedulerTest, LastShardsOfASealedJobAreHalvedSoEveryWorkerGetsSome) {
  v1::JobOptions options;
  options.set_shard_size(8);
  absl::StatusOr<std::string> job = scheduler_->CreateJob(options);
  ASSERT_TRUE(job.ok());
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(
        scheduler_->AddRoom(*job, Encoded(MakeRoom(absl::StrCat("room", i))), absl::OkStatus())
            .ok());
  }
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  FakeLink* one = Connect(1, 1);
  FakeLink* two = Connect(2, 1);
  // One shard of 8 and two idle workers: half goes out, then half of the rest.
  std::vector<v1::Task> first = one->Take();
  std::vector<v1::Task> second = two->Take();
  ASSERT_THAT(first, SizeIs(1));
  ASSERT_THAT(second, SizeIs(1));
  EXPECT_EQ(first[0].shard().units_size(), 4);
  EXPECT_EQ(second[0].shard().units_size(), 2);
  scheduler_->WorkerResult(1, LayoutAll(first[0]));
  scheduler_->WorkerResult(2, LayoutAll(second[0]));
  int units = 6;
  for (int round = 0; round < 8 && units < 8; ++round) {
    for (WorkerId id : {WorkerId{1}, WorkerId{2}}) {
      scheduler_->WorkerCredits(id, 1);
      for (const auto& task : links_[id]->Take()) {
        units += task.shard().units_size();
        scheduler_->WorkerResult(id, LayoutAll(task));
      }
    }
  }
  EXPECT_EQ(units, 8);
  const auto counts = ResultCounts(*job);
  EXPECT_EQ(counts.size(), 8u);
  for (const auto& [room, n] : counts) EXPECT_EQ(n, 1) << room;
}

TEST_F(SchedulerTest, NeverSendsMoreTasksThanCredits) {
  FakeLink* link = Connect(1, 2);
  const std::string job = Submit(10);  // 5 tasks
  std::vector<v1::Task> first = link->Take();
  EXPECT_THAT(first, SizeIs(2));
  EXPECT_EQ(scheduler_->TasksHeldBy(1), 2);
  // A result alone grants nothing: only credits open the window again.
  scheduler_->WorkerResult(1, LayoutAll(first[0]));
  EXPECT_THAT(link->Take(), SizeIs(0));
  scheduler_->WorkerCredits(1, 1);
  EXPECT_THAT(link->Take(), SizeIs(1));
}

TEST_F(SchedulerTest, EveryRoomGetsExactlyOneResultAndTheJobFinishes) {
  Connect(1, 3);
  Connect(2, 3);
  const std::string job = Submit(9, /*layouts=*/2);
  for (int round = 0; round < 20; ++round) {
    Complete(1);
    Complete(2);
  }
  absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  EXPECT_EQ(counts.size(), 18u);
  for (const auto& [unit, n] : counts) EXPECT_EQ(n, 1) << unit;
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  EXPECT_TRUE(Events(job).back().has_summary());
}

TEST_F(SchedulerTest, SilentWorkerTasksAreReassigned) {
  FakeLink* a = Connect(1, 2);
  FakeLink* b = Connect(2, 0);  // no credit yet: everything goes to a
  const std::string job = Submit(4);
  ASSERT_THAT(a->Take(), SizeIs(2));
  // b keeps heartbeating, a falls silent.
  clock_.Advance(absl::Seconds(1));
  scheduler_->WorkerHeartbeat(2, {});
  clock_.Advance(absl::Seconds(1.5));
  scheduler_->WorkerHeartbeat(2, {});
  scheduler_->WorkerCredits(2, 4);
  scheduler_->Tick();
  EXPECT_TRUE(a->closed);
  EXPECT_EQ(scheduler_->workers(), 1u);
  std::vector<v1::Task> moved = b->Take();
  ASSERT_THAT(moved, SizeIs(2));
  EXPECT_EQ(moved[0].attempt(), 2);
  for (const auto& t : moved) scheduler_->WorkerResult(2, LayoutAll(t));
  EXPECT_EQ(ResultCounts(job).size(), 4u);
  EXPECT_EQ(scheduler_->reassignments(), 2);
}

TEST_F(SchedulerTest, AWorkerGrantingMoreThanItsSlotsGetsNoMoreTasksThanThem) {
  FakeLink* greedy = Connect(1, 1000, /*slots=*/2);
  const std::string job = Submit(20);
  std::vector<v1::Task> held = greedy->Take();
  ASSERT_THAT(held, SizeIs(2));
  scheduler_->WorkerCredits(1, 1 << 20);
  EXPECT_THAT(greedy->Take(), IsEmpty());
  // The rest stays queued for a worker that runs it.
  FakeLink* other = Connect(2, 4, /*slots=*/4);
  EXPECT_THAT(other->Take(), SizeIs(4));
  // A finished task frees one place of the greedy worker's window, whatever it grants.
  scheduler_->WorkerResult(1, LayoutAll(held[0]));
  scheduler_->WorkerCredits(1, 1000);
  EXPECT_THAT(greedy->Take(), SizeIs(1));
}

TEST_F(SchedulerTest, ExpiredLeaseIsReassignedAndTheLateResultIsDropped) {
  FakeLink* a = Connect(1, 1);
  const std::string job = Submit(2);  // one task
  std::vector<v1::Task> held = a->Take();
  ASSERT_THAT(held, SizeIs(1));
  FakeLink* b = Connect(2, 1);
  // a heartbeats but never finishes; the lease runs out.
  for (int i = 0; i < 11; ++i) {
    clock_.Advance(absl::Seconds(1));
    scheduler_->WorkerHeartbeat(1, {});
    scheduler_->WorkerHeartbeat(2, {});
    scheduler_->Tick();
  }
  EXPECT_THAT(a->cancels, ::testing::ElementsAre(held[0].task_id()));
  std::vector<v1::Task> again = b->Take();
  ASSERT_THAT(again, SizeIs(1));
  EXPECT_NE(again[0].task_id(), held[0].task_id());
  // Both answer: the rooms still get one result each.
  scheduler_->WorkerResult(1, LayoutAll(held[0]));
  scheduler_->WorkerResult(2, LayoutAll(again[0]));
  absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  EXPECT_EQ(counts.size(), 2u);
  for (const auto& [unit, n] : counts) EXPECT_EQ(n, 1) << unit;
}

TEST_F(SchedulerTest, DuplicateOutcomesOfOneUnitCountOnce) {
  FakeLink* a = Connect(1, 1);
  const std::string job = Submit(1);
  std::vector<v1::Task> held = a->Take();
  ASSERT_THAT(held, SizeIs(1));
  v1::TaskResult result = LayoutAll(held[0]);
  *result.add_units() = result.units(0);  // the same unit twice in one result
  scheduler_->WorkerResult(1, result);
  scheduler_->WorkerResult(1, result);  // and the whole result again
  EXPECT_EQ(ResultCounts(job)["room0#0"], 1);
}

TEST_F(SchedulerTest, RoomFailsAfterMaxAttempts) {
  const std::string job = Submit(1);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    FakeLink* link = Connect(attempt, 1);
    std::vector<v1::Task> held = link->Take();
    ASSERT_THAT(held, SizeIs(1)) << "attempt " << attempt;
    EXPECT_EQ(held[0].attempt(), attempt);
    scheduler_->WorkerDisconnected(attempt);
  }
  std::vector<v1::JobEvent> events = Events(job);
  ASSERT_THAT(events, SizeIs(2));
  ASSERT_TRUE(events[0].has_room());
  EXPECT_EQ(events[0].room().error().code(), static_cast<int>(absl::StatusCode::kUnavailable));
  EXPECT_THAT(events[0].room().error().message(), ::testing::HasSubstr("room 'room0'"));
  EXPECT_THAT(events[0].room().error().message(), ::testing::HasSubstr("3 attempts"));
  EXPECT_TRUE(events[1].has_summary());
  // No task is left for a fourth worker.
  FakeLink* late = Connect(9, 5);
  EXPECT_THAT(late->Take(), SizeIs(0));
}

// A task stopped on an infrastructure error (the store unreachable) re-queues its rooms without
// charging them an attempt: more such returns than max_attempts, and the room still ends laid out,
// its result counting one attempt.
TEST_F(SchedulerTest, InfrastructureFailuresAreRetriedAndNotChargedToTheRoom) {
  const std::string job = Submit(2);
  FakeLink* link = Connect(1, 1);
  for (int i = 0; i < 5; ++i) {
    std::vector<v1::Task> held = link->Take();
    ASSERT_THAT(held, SizeIs(1)) << "return " << i;
    EXPECT_EQ(held[0].attempt(), 1);
    v1::TaskResult result;
    result.set_task_id(held[0].task_id());
    result.set_infrastructure(true);
    result.mutable_error()->set_code(static_cast<int>(absl::StatusCode::kUnavailable));
    result.mutable_error()->set_message("prior store GetRoomPriors: connection refused");
    scheduler_->WorkerResult(1, result);
    scheduler_->WorkerCredits(1, 1);
  }
  while (!link->tasks.empty()) Complete(1);
  EXPECT_EQ(scheduler_->infrastructure_retries(), 5);
  std::vector<v1::JobEvent> events = Events(job);
  int rooms = 0;
  for (const auto& e : events) {
    if (!e.has_room()) continue;
    ++rooms;
    EXPECT_FALSE(e.room().has_error()) << e.room().error().message();
    EXPECT_EQ(e.room().attempts(), 1) << e.room().room_id();
  }
  EXPECT_EQ(rooms, 2);
  EXPECT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
}

// Counts a client or a worker sends are range-checked: no signed overflow, no endless retries.
TEST_F(SchedulerTest, ClientAndWorkerCountsAreRangeChecked) {
  v1::JobOptions options;
  options.set_max_attempts(std::numeric_limits<int32_t>::max());
  absl::StatusOr<std::string> job = scheduler_->CreateJob(options);
  EXPECT_TRUE(absl::IsInvalidArgument(job.status())) << job.status();
  EXPECT_THAT(std::string(job.status().message()), ::testing::HasSubstr("max_attempts"));
  options.set_max_attempts(0);
  options.set_shard_size(-5);
  job = scheduler_->CreateJob(options);
  EXPECT_TRUE(absl::IsInvalidArgument(job.status())) << job.status();
  options.set_shard_size(std::numeric_limits<int32_t>::max());
  job = scheduler_->CreateJob(options);
  EXPECT_TRUE(absl::IsInvalidArgument(job.status())) << job.status();

  options.set_shard_size(0);
  options.mutable_layout()->set_max_density_level(60);  // 2^60 poses per metre
  job = scheduler_->CreateJob(options);
  EXPECT_TRUE(absl::IsInvalidArgument(job.status())) << job.status();
  EXPECT_THAT(std::string(job.status().message()), ::testing::HasSubstr("max_density_level"));
  options.mutable_layout()->clear_max_density_level();
  options.mutable_layout()->set_door_clearance_m(std::nan(""));
  job = scheduler_->CreateJob(options);
  EXPECT_TRUE(absl::IsInvalidArgument(job.status())) << job.status();
  options.mutable_layout()->set_door_clearance_m(-1);  // the door's width: fine
  job = scheduler_->CreateJob(options);
  EXPECT_TRUE(job.ok()) << job.status();

  // Credits summed from the network saturate instead of overflowing.
  FakeLink* link = Connect(1, std::numeric_limits<int32_t>::max());
  scheduler_->WorkerCredits(1, std::numeric_limits<int32_t>::max());
  scheduler_->WorkerCredits(1, std::numeric_limits<int32_t>::max());
  const std::string id = Submit(5);
  EXPECT_THAT(link->tasks, SizeIs(3));
  Complete(1);
  EXPECT_EQ(scheduler_->GetJob(id)->state(), v1::JOB_DONE);
}

// The models of the rooms of the hyper-relation tests: a worker's missing keys must be of them.
const std::vector<std::string> kBedroom = {"bed", "lamp", "stand", "desk", "chair"};

TEST_F(SchedulerTest, OneGenerationTaskPerMissingKeyAndWaitersRequeued) {
  FakeLink* link = Connect(1, 100);
  const std::string job = Submit(8, 1, kBedroom);  // 4 shards, all need the same key
  std::vector<v1::Task> shards = link->Take();
  ASSERT_THAT(shards, SizeIs(4));
  for (const auto& t : shards)
    scheduler_->WorkerResult(1, MissingHyper(t, "bed", {"lamp", "stand"}));
  std::vector<v1::Task> hyper = link->Take();
  ASSERT_THAT(hyper, SizeIs(1));
  ASSERT_TRUE(hyper[0].has_hyper());
  EXPECT_EQ(hyper[0].hyper().key().dominant(), "bed");
  EXPECT_EQ(hyper[0].hyper().prior_version(), 7u);
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 1);
  // A second job needing the key while it is generated waits for the same task.
  const std::string job2 = Submit(2, 1, kBedroom);
  for (const auto& t : link->Take())
    scheduler_->WorkerResult(1, MissingHyper(t, "bed", {"lamp", "stand"}));
  EXPECT_THAT(link->Take(), SizeIs(0));
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 1);
  // Generated: every waiting room is queued again (8 + 2 rooms, shards of 2).
  v1::TaskResult done;
  done.set_task_id(hyper[0].task_id());
  scheduler_->WorkerResult(1, done);
  std::vector<v1::Task> retried = link->Take();
  int units = 0;
  for (const auto& t : retried) {
    units += t.shard().units_size();
    scheduler_->WorkerResult(1, LayoutAll(t));
  }
  EXPECT_EQ(units, 10);
  EXPECT_EQ(ResultCounts(job).size(), 8u);
  EXPECT_EQ(ResultCounts(job2).size(), 2u);
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->hyper_generated(), 1);
  EXPECT_EQ(status->rooms_waited_for_hyper(), 8);
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  // A later job that misses the key again (a stale cache) does not generate it twice.
  const std::string job3 = Submit(2, 1, kBedroom);
  for (const auto& t : link->Take())
    scheduler_->WorkerResult(1, MissingHyper(t, "bed", {"lamp", "stand"}));
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 1);
}

// Missing keys that cannot be the room's (a model it lacks, a secondary more often than the room
// has it, more keys than objects) are a rejected result: no generation task starts, and the unit
// goes back to the queue for another worker.
TEST_F(SchedulerTest, MissingKeysThatAreNotTheRoomsAreRejected) {
  // Each forged answer comes from a worker of its own (a worker is disconnected after 3
  // rejected results), which is then given no more credit.
  Submit(1, 1, kBedroom);
  const std::vector<std::string> many_lamps(100, "lamp");
  const std::vector<std::pair<std::string, std::vector<std::string>>> answers = {
      {"sofa", {"lamp"}},
      {"bed", {"lamp", "tv"}},
      {"bed", many_lamps},
      {"bed", {}},
      {"bed", {"lamp", "stand"}}};
  for (size_t i = 0; i < answers.size(); ++i) {
    SCOPED_TRACE(answers[i].first);
    const WorkerId id = static_cast<WorkerId>(i + 1);
    FakeLink* link = Connect(id, 1);
    std::vector<v1::Task> tasks = link->Take();
    ASSERT_THAT(tasks, SizeIs(1));  // the room's unit, re-queued uncharged after each rejection
    ASSERT_TRUE(tasks[0].has_shard());
    scheduler_->WorkerResult(id, MissingHyper(tasks[0], answers[i].first, answers[i].second));
    const bool last = i + 1 == answers.size();
    EXPECT_EQ(scheduler_->hyper_tasks_created(), last ? 1 : 0);
    if (!last) scheduler_->WorkerDisconnected(id);
  }
}

TEST_F(SchedulerTest, FailedGenerationFailsItsWaiters) {
  FakeLink* link = Connect(1, 100);
  const std::string job = Submit(2, 1, kBedroom);
  for (const auto& t : link->Take())
    scheduler_->WorkerResult(1, MissingHyper(t, "desk", {"chair", "lamp"}));
  std::vector<v1::Task> hyper = link->Take();
  ASSERT_THAT(hyper, SizeIs(1));
  v1::TaskResult failed;
  failed.set_task_id(hyper[0].task_id());
  failed.mutable_error()->set_code(static_cast<int>(absl::StatusCode::kNotFound));
  failed.mutable_error()->set_message(
      "hyper-relation 'desk|chair,lamp': member 'lamp' has no priors");
  scheduler_->WorkerResult(1, failed);
  std::vector<v1::JobEvent> events = Events(job);
  ASSERT_THAT(events, SizeIs(3));
  EXPECT_EQ(events[0].room().error().code(), static_cast<int>(absl::StatusCode::kNotFound));
  EXPECT_TRUE(events[2].has_summary());
}

TEST_F(SchedulerTest, InvalidRoomGetsItsErrorAndTheOthersGoOn) {
  FakeLink* link = Connect(1, 10);
  v1::JobOptions options;
  absl::StatusOr<std::string> job = scheduler_->CreateJob(options);
  ASSERT_TRUE(job.ok());
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(MakeRoom("good0")), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_
                  ->AddRoom(*job, Encoded(MakeRoom("bad")),
                            absl::InvalidArgumentError("room 'bad': shape: fewer than 3 vertices"))
                  .ok());
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(MakeRoom("good1")), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  Complete(1);
  std::vector<v1::JobEvent> events = Events(*job);
  ASSERT_THAT(events, SizeIs(4));
  int errors = 0;
  for (const auto& e : events) {
    if (e.has_room() && e.room().has_error()) {
      ++errors;
      EXPECT_EQ(e.room().room_id(), "bad");
      EXPECT_EQ(e.room().error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
    }
  }
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(link->Take().size(), 0u);
}

TEST_F(SchedulerTest, UnknownJobIsNotFound) {
  EXPECT_TRUE(absl::IsNotFound(scheduler_->GetJob("nope").status()));
  EXPECT_TRUE(absl::IsNotFound(scheduler_->CancelJob("nope").status()));
  EXPECT_TRUE(absl::IsNotFound(scheduler_->EventLog("nope").status()));
}

TEST_F(SchedulerTest, CancelStopsDispatchAndTellsWorkers) {
  FakeLink* link = Connect(1, 1);
  const std::string job = Submit(6);
  std::vector<v1::Task> held = link->Take();
  ASSERT_THAT(held, SizeIs(1));
  absl::StatusOr<v1::JobStatus> status = scheduler_->CancelJob(job);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->state(), v1::JOB_CANCELLED);
  EXPECT_THAT(link->cancels, ::testing::ElementsAre(held[0].task_id()));
  scheduler_->WorkerCredits(1, 5);
  EXPECT_THAT(link->Take(), SizeIs(0));
}

TEST_F(SchedulerTest, RecoversUnfinishedJobFromTheJournal) {
  const std::string dir = FreshJournalDir();
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  FakeLink* link = Connect(1, 1);
  const std::string job = Submit(6);  // 3 tasks
  std::vector<v1::Task> first = link->Take();
  ASSERT_THAT(first, SizeIs(1));
  scheduler_->WorkerResult(1, LayoutAll(first[0]));  // 2 rooms done
  ASSERT_EQ(ResultCounts(job).size(), 2u);

  // Restart: a fresh scheduler on the same journal.
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->state(), v1::JOB_RUNNING);
  EXPECT_EQ(status->last_sequence(), 2u);
  EXPECT_EQ(status->progress().units_done(), 2);
  FakeLink* fresh = Connect(2, 10);
  std::vector<v1::Task> rest = fresh->Take();
  int units = 0;
  for (const auto& t : rest) {
    units += t.shard().units_size();
    scheduler_->WorkerResult(2, LayoutAll(t));
  }
  EXPECT_EQ(units, 4);
  absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  EXPECT_EQ(counts.size(), 6u);
  for (const auto& [unit, n] : counts) EXPECT_EQ(n, 1) << unit;
  EXPECT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
}

// Retention: a finished job leaves memory and the journal `retain` after it finished (also after
// a restart, from the time the journal keeps); unfinished jobs and younger ones stay; the
// journal's entries for it are gone.
TEST_F(SchedulerTest, FinishedJobsAreDeletedAfterTheRetentionAndUnfinishedOnesStay) {
  const std::string dir = FreshJournalDir();
  options_.retain = absl::Hours(1);
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  FakeLink* link = Connect(1, 100);
  const std::string old_job = Submit(4);
  Complete(1);
  ASSERT_EQ(scheduler_->GetJob(old_job)->state(), v1::JOB_DONE);
  clock_.Advance(absl::Minutes(40));
  const std::string young_job = Submit(2);
  Complete(1);
  ASSERT_EQ(scheduler_->GetJob(young_job)->state(), v1::JOB_DONE);
  link->Take();
  Connect(2, 0);  // no credits: the unfinished job stays unfinished
  scheduler_->WorkerDisconnected(1);
  const std::string open_job = Submit(2);

  // Restart: retention counts from the finish times the journal kept.
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  clock_.Advance(absl::Minutes(25));  // old_job finished 65 min ago, young_job 25 min ago
  scheduler_->Tick();
  EXPECT_EQ(scheduler_->GetJob(old_job).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(scheduler_->GetJob(young_job)->state(), v1::JOB_DONE);
  EXPECT_EQ(scheduler_->GetJob(open_job)->state(), v1::JOB_RUNNING);
  EXPECT_EQ(scheduler_->ListJobs().size(), 2u);

  std::set<std::string> jobs_in_journal;
  Journal::Visitor visitor;
  visitor.job = [&](const v1::JobRecord& r) { jobs_in_journal.insert(r.job_id()); };
  visitor.room = [&](const std::string& id, int, const v1::JournalRoom&) {
    jobs_in_journal.insert(id);
  };
  visitor.event = [&](const std::string& id, const v1::JobEvent&) { jobs_in_journal.insert(id); };
  visitor.attempts = [&](const std::string& id, int, int) { jobs_in_journal.insert(id); };
  visitor.hyper = [](const v1::HyperDoneRecord&) {};
  visitor.damaged = [](const std::string&, const std::string&) {};
  ASSERT_TRUE(journal_->Replay(visitor).ok());
  EXPECT_EQ(jobs_in_journal, (std::set<std::string>{young_job, open_job}));

  // An hour after it finished, the younger one goes too; the unfinished one never does.
  clock_.Advance(absl::Minutes(40));
  scheduler_->Tick();
  EXPECT_EQ(scheduler_->GetJob(young_job).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(scheduler_->GetJob(open_job)->state(), v1::JOB_RUNNING);
}

TEST_F(SchedulerTest, NoopTasksAreDispatchedAndCounted) {
  FakeLink* link = Connect(1, 4);
  scheduler_->AddNoopTasks(10);
  int rounds = 0;
  while (scheduler_->noop_completed() < 10 && rounds++ < 10) {
    for (const auto& t : link->Take()) {
      EXPECT_TRUE(t.has_noop());
      v1::TaskResult r;
      r.set_task_id(t.task_id());
      scheduler_->WorkerResult(1, r);
      scheduler_->WorkerCredits(1, 1);
    }
  }
  EXPECT_EQ(scheduler_->noop_completed(), 10);
  EXPECT_EQ(scheduler_->tasks_dispatched(), 10);
}

}  // namespace
}  // namespace hl::coordinator

namespace hl::coordinator {
namespace {

// A full disk: results the journal cannot take are not published and their rooms run again once
// it can; no new job, room or cancel is taken meanwhile; sequence numbers stay contiguous.
TEST_F(SchedulerTest, FullJournalPublishesNothingUnpersistedAndRedoesItOnceWritable) {
  auto owned = std::make_unique<FullDiskJournal>();
  FullDiskJournal* journal = owned.get();
  Make(std::move(owned));
  FakeLink* link = Connect(1, 10);
  const std::string job = Submit(4);
  std::vector<v1::Task> tasks = link->Take();
  ASSERT_THAT(tasks, SizeIs(2));

  journal->full = true;
  scheduler_->WorkerResult(1, LayoutAll(tasks[0]));
  EXPECT_TRUE(scheduler_->journal_failed());
  EXPECT_THAT(scheduler_->journal_status().message(), ::testing::HasSubstr("No space left"));
  scheduler_->WorkerResult(1, LayoutAll(tasks[1]));
  scheduler_->WorkerCredits(1, 2);
  EXPECT_TRUE(ResultCounts(job).empty());  // nothing published that the journal lacks
  EXPECT_TRUE(link->Take().empty());       // and nothing re-run while it still fails
  v1::JobOptions options;
  EXPECT_EQ(scheduler_->CreateJob(options).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(scheduler_->CancelJob(job).status().code(), absl::StatusCode::kUnavailable);
  clock_.Advance(absl::Milliseconds(100));
  scheduler_->Tick();  // the retry fails: still failed
  EXPECT_TRUE(scheduler_->journal_failed());

  journal->full = false;
  clock_.Advance(absl::Milliseconds(100));
  scheduler_->Tick();
  EXPECT_FALSE(scheduler_->journal_failed());
  for (int round = 0; round < 4; ++round) Complete(1);
  const absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  ASSERT_THAT(counts, SizeIs(4));
  for (const auto& [room, n] : counts) EXPECT_EQ(n, 1) << room;
  std::vector<v1::JobEvent> events = Events(job);
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().has_summary());
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(events[i].sequence(), i + 1);
  EXPECT_EQ(journal->sequences.size(), events.size());
}

// A room the journal cannot store is not the job's: the submission stops and resumes from the
// rooms the job has.
TEST_F(SchedulerTest, RoomTheJournalCannotStoreStopsTheSubmissionForAResume) {
  auto owned = std::make_unique<FullDiskJournal>();
  FullDiskJournal* journal = owned.get();
  Make(std::move(owned));
  absl::StatusOr<std::string> job = scheduler_->CreateJob(v1::JobOptions());
  ASSERT_TRUE(job.ok());
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(MakeRoom("r0")), absl::OkStatus()).ok());
  journal->full = true;
  EXPECT_EQ(scheduler_->AddRoom(*job, Encoded(MakeRoom("r1")), absl::OkStatus()).code(),
            absl::StatusCode::kUnavailable);
  EXPECT_EQ(scheduler_->ResumeSubmission(*job).status().code(), absl::StatusCode::kUnavailable);
  // Sealing now would drop the refused room: refused too, also once the journal is back.
  EXPECT_EQ(scheduler_->SealJob(*job).code(), absl::StatusCode::kUnavailable);
  journal->full = false;
  scheduler_->Tick();
  EXPECT_EQ(scheduler_->SealJob(*job).code(), absl::StatusCode::kUnavailable);
  EXPECT_FALSE(scheduler_->GetJob(*job)->sealed());
  scheduler_->Tick();
  absl::StatusOr<int> have = scheduler_->ResumeSubmission(*job);
  ASSERT_TRUE(have.ok()) << have.status();
  EXPECT_EQ(*have, 1);
  ASSERT_TRUE(scheduler_->AddRoom(*job, Encoded(MakeRoom("r1")), absl::OkStatus()).ok());
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  EXPECT_EQ(scheduler_->GetJob(*job)->rooms_received(), 2);
}

// The batches a submission stream had posted behind one the journal refused (or behind its end)
// are dropped, not stored in the refused rooms' places: only the newest submission's rooms, in
// order, are taken, and a resume takes them from the rooms the job has.
TEST_F(SchedulerTest, BatchesBehindARefusedOneAreDroppedNotShiftedIntoItsPlace) {
  auto owned = std::make_unique<FullDiskJournal>();
  FullDiskJournal* journal = owned.get();
  Make(std::move(owned));
  absl::StatusOr<std::string> job = scheduler_->CreateJob(v1::JobOptions());
  ASSERT_TRUE(job.ok());
  absl::StatusOr<uint64_t> first = scheduler_->Submission(*job);
  ASSERT_TRUE(first.ok());
  auto batch = [&](std::initializer_list<const char*> ids, uint64_t submission, int at) {
    std::vector<EncodedRoom> rooms;
    for (const char* id : ids) rooms.push_back(Encoded(MakeRoom(id)));
    const std::vector<absl::Status> ok(rooms.size(), absl::OkStatus());
    const SubmissionMark mark{submission, at};
    return scheduler_->AddRooms(*job, std::move(rooms), ok, &mark);
  };
  ASSERT_TRUE(batch({"r0", "r1"}, *first, 0).ok());
  journal->full = true;
  EXPECT_EQ(batch({"r2", "r3"}, *first, 2).code(), absl::StatusCode::kUnavailable);
  journal->full = false;
  scheduler_->Tick();
  scheduler_->Tick();  // the journal is writable again
  // The next batch the stream had posted: the job has 2 rooms, not 4, so it is not r2's place.
  EXPECT_EQ(batch({"r4", "r5"}, *first, 4).code(), absl::StatusCode::kFailedPrecondition);
  // Nor is the stopped submission's batch taken at the right place.
  EXPECT_EQ(batch({"r2", "r3"}, *first, 2).code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(scheduler_->GetJob(*job)->rooms_received(), 2);

  absl::StatusOr<int> have = scheduler_->ResumeSubmission(*job);
  ASSERT_TRUE(have.ok()) << have.status();
  EXPECT_EQ(*have, 2);
  absl::StatusOr<uint64_t> second = scheduler_->Submission(*job);
  ASSERT_TRUE(second.ok());
  EXPECT_NE(*second, *first);
  EXPECT_EQ(batch({"r2", "r3"}, *first, 2).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(batch({"r2", "r3"}, *second, 2).ok());
  EXPECT_EQ(batch({"r3"}, *second, 3).code(), absl::StatusCode::kFailedPrecondition);  // overlap
  ASSERT_TRUE(batch({"r4", "r5"}, *second, 4).ok());
  ASSERT_TRUE(scheduler_->SealJob(*job).ok());
  EXPECT_EQ(scheduler_->GetJob(*job)->rooms_received(), 6);
  // A submission that ended (here: sealed) takes nothing more.
  EXPECT_EQ(batch({"r6"}, *second, 6).code(), absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace hl::coordinator

namespace hl::coordinator {
namespace {

// A corrupt journal entry fails its own job with DATA_LOSS naming it; the other job recovers and
// finishes.
TEST_F(SchedulerTest, CorruptJournalEntryFailsItsJobAndTheOthersRecover) {
  const std::string dir = FreshJournalDir();
  absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir);
  ASSERT_TRUE(journal.ok()) << journal.status();
  Make(*std::move(journal));
  const std::string good = Submit(2);
  const std::string bad = Submit(2);
  scheduler_.reset();
  journal_.reset();
  {
    absl::StatusOr<JournalDb> db = JournalDb::Open(dir, rocksdb::Options(), /*read_only=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    const std::string room = "r/" + bad + "/0000000001";
    ASSERT_TRUE(db->db()
                    ->Put(rocksdb::WriteOptions(), db->handle_of(room), room, "\xff\xff not a room")
                    .ok());
    ASSERT_TRUE(
        db->db()->Put(rocksdb::WriteOptions(), db->handle_of("x/garbage"), "x/garbage", "?").ok());
  }
  journal = OpenRocksDbJournal(dir);
  ASSERT_TRUE(journal.ok()) << journal.status();
  Make(*std::move(journal));
  ASSERT_TRUE(scheduler_->Recover().ok());
  absl::StatusOr<v1::JobStatus> failed = scheduler_->GetJob(bad);
  ASSERT_TRUE(failed.ok());
  EXPECT_EQ(failed->state(), v1::JOB_FAILED);
  EXPECT_THAT(failed->message(), ::testing::HasSubstr("DATA_LOSS"));
  EXPECT_THAT(failed->message(), ::testing::HasSubstr(bad));
  std::vector<v1::JobEvent> events = Events(bad);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().summary().state(), v1::JOB_FAILED);  // a re-attached client is told

  EXPECT_EQ(scheduler_->GetJob(good)->state(), v1::JOB_RUNNING);
  Connect(1, 10);
  for (int round = 0; round < 3; ++round) Complete(1);
  EXPECT_EQ(ResultCounts(good).size(), 2u);
  EXPECT_EQ(scheduler_->GetJob(good)->state(), v1::JOB_DONE);
}

// Jobs recovery finds damaged, or finished in a record of an older form, answer with their status
// and expire under retention like any other finished job (a damaged one's status and event log
// are held in memory).
TEST_F(SchedulerTest, DamagedAndOldFormFinishedJobsAnswerAndExpireUnderRetention) {
  const std::string dir = FreshJournalDir();
  options_.retain = absl::Hours(1);
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  const std::string damaged = Submit(2);
  scheduler_.reset();
  journal_.reset();
  {
    absl::StatusOr<JournalDb> db = JournalDb::Open(dir, rocksdb::Options(), /*read_only=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    auto put = [&](const std::string& key, const std::string& value) {
      ASSERT_TRUE(db->db()->Put(rocksdb::WriteOptions(), db->handle_of(key), key, value).ok());
    };
    put("r/" + damaged + "/0000000001", "\xff\xff not a room");
    // A record under another job's key, and a cancelled job's record from before finish times
    // and final statuses were kept.
    v1::JobRecord stray;
    stray.set_job_id("elsewhere");
    stray.set_state(v1::JOB_RUNNING);
    put("j/misfiled", stray.SerializeAsString());
    v1::JobRecord old;
    old.set_job_id("old");
    old.set_state(v1::JOB_CANCELLED);
    old.set_sealed(true);
    put("j/old", old.SerializeAsString());
  }
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  EXPECT_EQ(scheduler_->unfinished_jobs(), 0u);
  EXPECT_EQ(scheduler_->GetJob(damaged)->state(), v1::JOB_FAILED);
  EXPECT_EQ(Events(damaged).back().summary().state(), v1::JOB_FAILED);
  absl::StatusOr<v1::JobStatus> misfiled = scheduler_->GetJob("misfiled");
  ASSERT_TRUE(misfiled.ok()) << misfiled.status();
  EXPECT_EQ(misfiled->state(), v1::JOB_FAILED);
  EXPECT_THAT(misfiled->message(), ::testing::HasSubstr("elsewhere"));
  EXPECT_TRUE(absl::IsNotFound(scheduler_->GetJob("elsewhere").status()));
  absl::StatusOr<v1::JobStatus> old = scheduler_->GetJob("old");
  ASSERT_TRUE(old.ok()) << old.status();
  EXPECT_EQ(old->state(), v1::JOB_CANCELLED);

  clock_.Advance(absl::Minutes(59));
  scheduler_->Tick();
  EXPECT_TRUE(scheduler_->GetJob(damaged).ok()) << "retention starts at the restart";
  clock_.Advance(absl::Minutes(2));
  scheduler_->Tick();
  for (const std::string& id : {damaged, std::string("misfiled"), std::string("old")}) {
    EXPECT_TRUE(absl::IsNotFound(scheduler_->GetJob(id).status())) << id;
  }
  EXPECT_THAT(scheduler_->ListJobs(), IsEmpty());
}

// The journal is the source of truth: past the room window, a job's rooms are read from it when
// their shard goes out, not before (a queued job holds none of them in memory).
TEST_F(SchedulerTest, RoomsAreReadFromTheJournalWhenTheirShardIsDispatched) {
  auto owned = std::make_unique<ReadRecordingJournal>(NewMemoryJournal());
  ReadRecordingJournal* journal = owned.get();
  options_.room_window_bytes = 0;
  Make(std::move(owned));
  const std::string job = Submit(10);  // 5 shards of 2 rooms
  EXPECT_EQ(journal->ReadsOf("r/"), 0);
  Connect(1, 2);
  EXPECT_EQ(journal->ReadsOf("r/"), 4);  // two shards dispatched
  CompleteAll(1);
  EXPECT_EQ(journal->ReadsOf("r/"), 10);  // each room once
  EXPECT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
  absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  EXPECT_EQ(counts.size(), 10u);
  for (const auto& [unit, n] : counts) EXPECT_EQ(n, 1) << unit;
}

// Rooms received and not yet dispatched stay in the room window while it has space: they go
// out without a journal read; a room sent again (its worker lost) is read from the journal.
TEST_F(SchedulerTest, RoomsInTheWindowGoOutWithoutAJournalRead) {
  auto owned = std::make_unique<ReadRecordingJournal>(NewMemoryJournal());
  ReadRecordingJournal* journal = owned.get();
  Make(std::move(owned));
  const std::string job = Submit(10);  // 5 shards of 2 rooms
  Connect(1, 2);
  EXPECT_EQ(journal->ReadsOf("r/"), 0);
  // The worker is lost with its two shards: their 4 rooms go out again, from the journal.
  scheduler_->WorkerDisconnected(1);
  Connect(2, 10);
  EXPECT_EQ(journal->ReadsOf("r/"), 4);
  CompleteAll(2);
  EXPECT_EQ(journal->ReadsOf("r/"), 4);
  EXPECT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
  absl::flat_hash_map<std::string, int> counts = ResultCounts(job);
  EXPECT_EQ(counts.size(), 10u);
  for (const auto& [unit, n] : counts) EXPECT_EQ(n, 1) << unit;
}

// A running job's events beyond the log's tail are read from the journal; a finished job keeps
// only its status, and a client re-attaching from sequence 1 still gets every event once.
TEST_F(SchedulerTest, AFinishedJobKeepsOnlyItsStatusAndItsEventsAreServedFromTheJournal) {
  const int rooms = static_cast<int>(JobEventLog::kDefaultTail) + 100;
  const std::string job = Submit(rooms);
  std::shared_ptr<JobEventLog> log = *scheduler_->EventLog(job);
  Connect(1, 1);
  int completed = 0;
  while (!links_[1]->tasks.empty()) {
    Complete(1);
    completed += 2;
    EXPECT_LE(log->events_in_memory(), JobEventLog::kDefaultTail) << completed;
  }
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  EXPECT_EQ(status->progress().units_done(), rooms);
  EXPECT_EQ(status->last_sequence(), static_cast<uint64_t>(rooms) + 1);
  EXPECT_EQ(log->events_in_memory(), 0u);
  std::vector<v1::JobEvent> events = Events(job);
  ASSERT_EQ(events.size(), static_cast<size_t>(rooms) + 1);
  std::set<std::string> seen;
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence(), i + 1);
    if (events[i].has_room()) {
      EXPECT_TRUE(seen.insert(events[i].room().room_id()).second);
    }
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(rooms));
  EXPECT_TRUE(events.back().has_summary());
}

// A finished job leaves memory: what clients ask of it is read from its journal record, and its
// events from the journal, by a log made when a client re-attaches.
TEST_F(SchedulerTest, AFinishedJobLeavesMemoryAndClientsReadItsStatusFromTheJournal) {
  Connect(1, 4);
  const std::string job = Submit(3);
  EXPECT_EQ(scheduler_->unfinished_jobs(), 1u);
  std::shared_ptr<JobEventLog> live = *scheduler_->EventLog(job);
  CompleteAll(1);
  EXPECT_EQ(scheduler_->unfinished_jobs(), 0u);
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  EXPECT_EQ(status->progress().units_done(), 3);
  EXPECT_EQ(status->last_sequence(), 4u);
  absl::StatusOr<v1::JobRecord> record = journal_->GetJob(job);
  ASSERT_TRUE(record.ok()) << record.status();
  EXPECT_EQ(record->final_status().SerializeAsString(), status->SerializeAsString());
  ASSERT_THAT(scheduler_->ListJobs(), SizeIs(1));
  EXPECT_EQ(scheduler_->ListJobs()[0].SerializeAsString(), status->SerializeAsString());
  EXPECT_EQ(*scheduler_->JobOwner(job), "");
  EXPECT_EQ(scheduler_->CancelJob(job)->SerializeAsString(), status->SerializeAsString());
  EXPECT_TRUE(absl::IsFailedPrecondition(scheduler_->ResumeSubmission(job).status()));
  EXPECT_TRUE(absl::IsFailedPrecondition(
      scheduler_->AddRoom(job, Encoded(MakeRoom("late")), absl::OkStatus())));

  // The log a client streamed from goes on serving it; one re-attaching later gets a log of its
  // own, closed, with every event from the journal.
  EXPECT_EQ(*scheduler_->EventLog(job), live);
  live.reset();
  std::shared_ptr<JobEventLog> again = *scheduler_->EventLog(job);
  EXPECT_TRUE(again->closed());
  EXPECT_EQ(again->last_sequence(), 4u);
  EXPECT_EQ(again->events_in_memory(), 0u);
  EXPECT_EQ(*scheduler_->EventLog(job), again) << "readers at once share one log";
  again.reset();
  std::vector<v1::JobEvent> events = Events(job);
  ASSERT_THAT(events, SizeIs(4));
  EXPECT_TRUE(events.back().has_summary());

  // Its status is the journal's: a record that lost its final status is an error naming the job
  // (listed with the state memory keeps).
  v1::JobRecord stripped = *record;
  stripped.clear_final_status();
  ASSERT_TRUE(journal_->PutJob(stripped).ok());
  absl::StatusOr<v1::JobStatus> lost = scheduler_->GetJob(job);
  EXPECT_TRUE(absl::IsDataLoss(lost.status())) << lost.status();
  EXPECT_THAT(lost.status().message(), ::testing::HasSubstr(job));
  EXPECT_TRUE(absl::IsDataLoss(scheduler_->EventLog(job).status()));
  ASSERT_THAT(scheduler_->ListJobs(), SizeIs(1));
  EXPECT_EQ(scheduler_->ListJobs()[0].job_id(), job);
  EXPECT_EQ(scheduler_->ListJobs()[0].state(), v1::JOB_DONE);
  EXPECT_THAT(scheduler_->ListJobs()[0].message(), ::testing::HasSubstr("final status"));
}

// A final record the journal refused is held in memory, answered from there, and written once the
// journal takes writes again.
TEST_F(SchedulerTest, AFinalRecordTheJournalRefusedIsHeldAndWrittenOnceItCan) {
  auto owned = std::make_unique<FullDiskJournal>();
  FullDiskJournal* journal = owned.get();
  Make(std::move(owned));
  FakeLink* link = Connect(1, 4);
  const std::string job = Submit(2);
  std::vector<v1::Task> tasks = link->Take();
  ASSERT_THAT(tasks, SizeIs(1));
  journal->refuse_job_records = true;
  scheduler_->WorkerResult(1, LayoutAll(tasks[0]));
  EXPECT_TRUE(scheduler_->journal_failed());
  EXPECT_EQ(scheduler_->unfinished_jobs(), 0u);
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(job);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  EXPECT_FALSE(journal->GetJob(job)->has_final_status());
  EXPECT_EQ(Events(job).size(), 3u);

  journal->refuse_job_records = false;
  clock_.Advance(absl::Milliseconds(100));
  scheduler_->Tick();
  EXPECT_FALSE(scheduler_->journal_failed());
  absl::StatusOr<v1::JobRecord> record = journal->GetJob(job);
  ASSERT_TRUE(record.ok()) << record.status();
  EXPECT_EQ(record->final_status().SerializeAsString(), status->SerializeAsString());
  EXPECT_EQ(scheduler_->GetJob(job)->SerializeAsString(), status->SerializeAsString());
}

// Recovery reads every job's record but no entry of a finished job: its restart time and memory
// do not grow with finished history. The finished job still answers with its status and events.
TEST_F(SchedulerTest, RecoveryReadsNoEntryOfAFinishedJob) {
  const std::string dir = FreshJournalDir();
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  Connect(1, 100);
  const std::string done = Submit(6);
  CompleteAll(1);
  ASSERT_EQ(scheduler_->GetJob(done)->state(), v1::JOB_DONE);
  scheduler_->WorkerDisconnected(1);
  const std::string open = Submit(4);

  scheduler_.reset();
  journal_.reset();
  absl::StatusOr<std::unique_ptr<Journal>> reopened = OpenRocksDbJournal(dir);
  ASSERT_TRUE(reopened.ok()) << reopened.status();
  auto owned = std::make_unique<ReadRecordingJournal>(*std::move(reopened));
  ReadRecordingJournal* journal = owned.get();
  Make(std::move(owned));
  ASSERT_TRUE(scheduler_->Recover().ok());
  for (const char* kind : {"r/", "e/", "a/"}) {
    EXPECT_EQ(journal->ReadsOf(absl::StrCat(kind, done, "/")), 0) << kind;
  }
  EXPECT_EQ(journal->ReadsOf(absl::StrCat("r/", open, "/")), 4);
  absl::StatusOr<v1::JobStatus> status = scheduler_->GetJob(done);
  ASSERT_TRUE(status.ok());
  EXPECT_EQ(status->state(), v1::JOB_DONE);
  EXPECT_EQ(status->progress().units_done(), 6);
  EXPECT_EQ(status->last_sequence(), 7u);
  EXPECT_EQ(Events(done).size(), 7u);
  EXPECT_EQ(scheduler_->GetJob(open)->state(), v1::JOB_RUNNING);
  Connect(2, 100);
  CompleteAll(2);
  EXPECT_EQ(scheduler_->GetJob(open)->state(), v1::JOB_DONE);
}

// After a restart, finished jobs (kept as their ids) and unfinished ones (read further) are
// listed in creation order, whatever their ids' order.
TEST_F(SchedulerTest, RecoveryListsFinishedAndUnfinishedJobsInCreationOrder) {
  const std::string dir = FreshJournalDir();
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  Connect(1, 100);
  auto create = [&](const std::string& id, bool finish) {
    absl::SleepFor(absl::Milliseconds(3));  // creation times a millisecond apart
    v1::JobOptions options;
    options.set_job_id(id);
    ASSERT_TRUE(scheduler_->CreateJob(options).ok());
    ASSERT_TRUE(scheduler_->AddRoom(id, Encoded(MakeRoom(id)), absl::OkStatus()).ok());
    if (!finish) return;
    ASSERT_TRUE(scheduler_->SealJob(id).ok());
    CompleteAll(1);
    ASSERT_EQ(scheduler_->GetJob(id)->state(), v1::JOB_DONE);
  };
  create("d", true);
  create("c", false);  // a submission the restart cuts
  create("b", true);
  create("a", true);
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  std::vector<std::string> listed;
  for (const v1::JobStatus& status : scheduler_->ListJobs()) listed.push_back(status.job_id());
  EXPECT_THAT(listed, ::testing::ElementsAre("d", "c", "b", "a"));
  EXPECT_EQ(scheduler_->unfinished_jobs(), 1u);
  EXPECT_EQ(scheduler_->GetJob("c")->state(), v1::JOB_RUNNING);
  EXPECT_EQ(scheduler_->GetJob("b")->progress().units_done(), 1);
}

// A page token goes on at the job it names, also after jobs expired and a restart renumbered
// the places of the others.
TEST_F(SchedulerTest, PageTokensGoOnAtTheirJobAfterARestart) {
  const std::string dir = FreshJournalDir();
  options_.retain = absl::Hours(1);
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  Connect(1, 100);
  auto finish = [&](const std::string& id) {
    absl::SleepFor(absl::Milliseconds(3));  // creation times a millisecond apart
    v1::JobOptions options;
    options.set_job_id(id);
    ASSERT_TRUE(scheduler_->CreateJob(options).ok());
    ASSERT_TRUE(scheduler_->AddRoom(id, Encoded(MakeRoom(id)), absl::OkStatus()).ok());
    ASSERT_TRUE(scheduler_->SealJob(id).ok());
    CompleteAll(1);
  };
  auto ids = [](const std::vector<v1::JobStatus>& jobs) {
    std::vector<std::string> out;
    for (const auto& job : jobs) out.push_back(job.job_id());
    return out;
  };
  finish("a");
  clock_.Advance(absl::Minutes(40));
  for (const char* id : {"b", "c", "d", "e"}) finish(id);
  std::string token;
  absl::StatusOr<std::vector<v1::JobStatus>> page = scheduler_->ListJobs("", "", 2, &token);
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_THAT(ids(*page), ::testing::ElementsAre("a", "b"));
  EXPECT_EQ(token, "3:c");
  clock_.Advance(absl::Minutes(25));
  scheduler_->Tick();  // "a" expires
  ASSERT_TRUE(absl::IsNotFound(scheduler_->GetJob("a").status()));

  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  std::string next;
  page = scheduler_->ListJobs("", token, 2, &next);
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_THAT(ids(*page), ::testing::ElementsAre("c", "d"));
  page = scheduler_->ListJobs("", next, 2, &next);
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_THAT(ids(*page), ::testing::ElementsAre("e"));
  EXPECT_EQ(next, "");
  EXPECT_TRUE(absl::IsInvalidArgument(scheduler_->ListJobs("", "x:c", 2, &next).status()));
}

// The generations a long history ends are not all kept: memory and the journal's h/ records hold
// the last max_ended_hyper ended ones, a restart trims the journal to the bound (and drops other
// prior versions' records), and a room that misses a forgotten key has it generated again.
TEST_F(SchedulerTest, EndedGenerationsAreBoundedInMemoryAndTheJournal) {
  const std::string dir = FreshJournalDir();
  options_.max_ended_hyper = 2;
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  FakeLink* link = Connect(1, 100);
  const std::vector<std::pair<std::string, std::vector<std::string>>> keys = {
      {"bed", {"lamp"}},
      {"bed", {"stand"}},
      {"bed", {"lamp", "stand"}},
      {"desk", {"chair"}},
      {"desk", {"lamp"}}};
  auto run_room_missing = [&](const std::pair<std::string, std::vector<std::string>>& key) {
    const std::string job = Submit(1, 1, kBedroom);
    std::vector<v1::Task> tasks = link->Take();
    EXPECT_THAT(tasks, SizeIs(1));
    scheduler_->WorkerResult(1, MissingHyper(tasks[0], key.first, key.second));
    for (const v1::Task& t : link->Take()) {
      if (t.has_hyper()) {
        v1::TaskResult done;
        done.set_task_id(t.task_id());
        scheduler_->WorkerResult(1, done);
      } else {
        scheduler_->WorkerResult(1, LayoutAll(t));
      }
    }
    CompleteAll(1);
    EXPECT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
  };
  std::string last_key;  // of the last h/ record h_records() saw
  auto h_records = [&] {
    int n = 0;
    EXPECT_TRUE(journal_
                    ->Scan("h/", "h0",
                           [&](absl::string_view, absl::string_view value) {
                             v1::HyperDoneRecord record;
                             EXPECT_TRUE(record.ParseFromString(std::string(value)));
                             last_key = record.key();
                             ++n;
                             return true;
                           })
                    .ok());
    return n;
  };
  for (const auto& key : keys) run_room_missing(key);
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 5);
  EXPECT_EQ(h_records(), 2);
  run_room_missing(keys.back());  // kept: waits for nothing
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 5);
  run_room_missing(keys.front());  // forgotten: generated again
  EXPECT_EQ(scheduler_->hyper_tasks_created(), 6);
  EXPECT_EQ(h_records(), 2);

  options_.max_ended_hyper = 1;
  ASSERT_NO_FATAL_FAILURE(OpenJournal(dir));
  ASSERT_TRUE(scheduler_->Recover().ok());
  EXPECT_EQ(h_records(), 1);
  EXPECT_EQ(last_key, "bed|lamp") << "the generation that ended last, not the last by key";
  scheduler_.reset();
  journal_.reset();
  absl::StatusOr<std::unique_ptr<Journal>> reopened = OpenRocksDbJournal(dir);
  ASSERT_TRUE(reopened.ok());
  Make(*std::move(reopened));
  scheduler_->set_prior_version(8);  // new priors: the old version's generations are not theirs
  ASSERT_TRUE(scheduler_->Recover().ok());
  EXPECT_EQ(h_records(), 0);
}

// Job ids name journal keys: one that could be read as part of another job's keys is refused.
TEST_F(SchedulerTest, JobIdsOutsideTheSafeAlphabetAreRefused) {
  for (const std::string& bad :
       std::vector<std::string>{"a/b", "a b", std::string("a\0b", 3), std::string(129, 'x')}) {
    v1::JobOptions options;
    options.set_job_id(bad);
    absl::StatusOr<std::string> id = scheduler_->CreateJob(options);
    EXPECT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    if (!id.ok()) {
      EXPECT_THAT(std::string(id.status().message()), ::testing::HasSubstr("job_id"));
    }
  }
  v1::JobOptions options;
  options.set_job_id("Nightly-2026.12:run_1");
  EXPECT_TRUE(scheduler_->CreateJob(options).ok());
}

// Retention waits for a client still reading a finished job's events (its stream holds the log),
// so that a slow reader is never cut off by the deletion.
TEST_F(SchedulerTest, RetentionWaitsForAClientReadingTheJobsEvents) {
  options_.retain = absl::Seconds(1);
  Make(NewMemoryJournal());
  Connect(1, 100);
  const std::string job = Submit(4);
  CompleteAll(1);
  ASSERT_EQ(scheduler_->GetJob(job)->state(), v1::JOB_DONE);
  std::shared_ptr<JobEventLog> reader = *scheduler_->EventLog(job);
  clock_.Advance(absl::Seconds(5));
  scheduler_->Tick();
  EXPECT_TRUE(scheduler_->GetJob(job).ok());
  EXPECT_EQ(Events(job).size(), 5u);
  reader.reset();
  clock_.Advance(absl::Seconds(2));
  scheduler_->Tick();
  EXPECT_EQ(scheduler_->GetJob(job).status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace hl::coordinator
