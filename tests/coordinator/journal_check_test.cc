// A journal damaged on disk - a table block or the write-ahead log overwritten in the middle -
// is named on open, `VerifyJournal` says which job is damaged and which is whole, and
// `SalvageJournal` keeps every readable entry: the whole job intact, the damaged one recorded as
// such (the coordinator fails it), the damaged journal kept beside the new one.
#include "coordinator/journal_check.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "coordinator/journal.h"
#include "coordinator/journal_families.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::coordinator {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kBigRooms = 120;  // job-a: most of the journal's bytes
constexpr int kSmallRooms = 5;  // job-b: written last

void WriteJob(Journal& journal, const std::string& id, int rooms, std::mt19937& random) {
  v1::JobRecord record;
  record.set_job_id(id);
  record.set_state(v1::JOB_DONE);
  record.set_sealed(true);
  record.set_rooms(rooms);
  ASSERT_TRUE(journal.PutJob(record).ok());
  for (int i = 0; i < rooms; ++i) {
    v1::JournalRoom room;
    std::string bytes(1024, '\0');  // incompressible, so the tables are as large as the data
    for (char& c : bytes) c = static_cast<char>(random());
    room.set_room(bytes);
    ASSERT_TRUE(journal.PutRoom(id, i, room).ok());
  }
  for (int i = 1; i <= rooms; ++i) {
    v1::JobEvent event;
    event.set_sequence(static_cast<uint64_t>(i));
    event.mutable_room()->set_room_id(absl::StrCat(id, "-room-", i));
    ASSERT_TRUE(journal.PutEvent(id, event).ok());
  }
}

// The file of `dir` whose name ends with `suffix` (the largest one).
std::string FileEndingWith(const std::string& dir, const std::string& suffix) {
  std::string best;
  uintmax_t size = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().string();
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        entry.file_size() > size) {
      best = name;
      size = entry.file_size();
    }
  }
  return best;
}

// Overwrites 256 bytes at `share` of the file's length.
void Damage(const std::string& path, double share) {
  const auto size = fs::file_size(path);
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(static_cast<double>(size) * share));
  const std::string junk(256, '\x5a');
  file.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

class JournalCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = absl::StrCat(
        "hl_journal_check_", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    // The journal in the test's scratch folder, with what a salvage moves aside beside it.
    dir_ = testing::ScratchDir(name) + "/journal";
    std::mt19937 random(7);
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir_);
    ASSERT_TRUE(journal.ok()) << journal.status();
    WriteJob(**journal, "job-a", kBigRooms, random);
    WriteJob(**journal, "job-b", kSmallRooms, random);
  }

  // Moves the journal's log into a table, as RocksDB does once its memtable fills.
  void Flush() {
    absl::StatusOr<JournalDb> db = JournalDb::Open(dir_, rocksdb::Options(), /*read_only=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE(db->FlushAll().ok());
  }

  // What the journal replays, after a salvage: rooms and events per job, and damaged jobs.
  struct Replayed {
    std::map<std::string, std::set<int>> rooms;
    std::map<std::string, std::set<uint64_t>> events;
    std::map<std::string, std::string> damaged;
  };
  Replayed Replay() {
    Replayed out;
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir_);
    EXPECT_TRUE(journal.ok()) << journal.status();
    if (!journal.ok()) return out;
    Journal::Visitor visitor;
    visitor.room = [&](const std::string& job, int i, v1::JournalRoom) {
      out.rooms[job].insert(i);
    };
    visitor.event = [&](const std::string& job, v1::JobEvent e) {
      out.events[job].insert(e.sequence());
    };
    visitor.damaged = [&](const std::string& job, const std::string& why) {
      out.damaged[job] = why;
    };
    EXPECT_TRUE((*journal)->Replay(visitor).ok());
    return out;
  }

  // Opening and replaying the damaged journal fails, naming the damage and the salvage command.
  void ExpectOpenOrReplayNamesTheSalvage() {
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir_);
    absl::Status status = journal.status();
    if (journal.ok()) status = (*journal)->Replay(Journal::Visitor());
    EXPECT_TRUE(absl::IsDataLoss(status)) << status;
    EXPECT_THAT(status.message(), HasSubstr("hyperlayout journal salvage --state " + dir_));
  }

  // Verify finds job-a damaged and job-b whole; salvage keeps job-b whole and records job-a.
  void ExpectVerifyAndSalvage() {
    absl::StatusOr<JournalCheck> check = VerifyJournal(dir_);
    ASSERT_TRUE(check.ok()) << check.status();
    EXPECT_FALSE(check->whole());
    ASSERT_EQ(check->jobs.size(), 2u);
    EXPECT_EQ(check->jobs[0].job_id, "job-a");
    EXPECT_NE(check->jobs[0].damage, "");
    EXPECT_EQ(check->jobs[1].job_id, "job-b");
    EXPECT_EQ(check->jobs[1].damage, "") << check->jobs[1].damage;

    absl::StatusOr<SalvageReport> report = SalvageJournal(dir_);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_EQ(report->found.damaged_jobs(), 1);
    EXPECT_TRUE(fs::exists(report->damaged_copy));
    const Replayed replayed = Replay();
    EXPECT_EQ(replayed.rooms.at("job-b").size(), static_cast<size_t>(kSmallRooms));
    EXPECT_EQ(replayed.events.at("job-b").size(), static_cast<size_t>(kSmallRooms));
    ASSERT_TRUE(replayed.damaged.contains("job-a"));
    EXPECT_FALSE(replayed.damaged.contains("job-b"));

    // The salvaged journal is readable whole; job-a stays recorded as failed by the salvage.
    check = VerifyJournal(dir_);
    ASSERT_TRUE(check.ok()) << check.status();
    EXPECT_TRUE(check->whole());
    ASSERT_EQ(check->jobs.size(), 2u);
    EXPECT_TRUE(check->jobs[0].salvaged);
  }

  std::string dir_;
};

TEST_F(JournalCheckTest, WholeJournalVerifiesWhole) {
  Flush();
  absl::StatusOr<JournalCheck> check = VerifyJournal(dir_);
  ASSERT_TRUE(check.ok()) << check.status();
  EXPECT_TRUE(check->whole());
  EXPECT_EQ(check->entries, 2 + 2 * (kBigRooms + kSmallRooms));
  ASSERT_EQ(check->jobs.size(), 2u);
  EXPECT_EQ(check->jobs[0].rooms, kBigRooms);
  EXPECT_EQ(check->jobs[1].events, kSmallRooms);
  EXPECT_TRUE(absl::IsNotFound(VerifyJournal(dir_ + "-absent").status()));
}

TEST_F(JournalCheckTest, DamagedTableBlockFailsItsJobAloneAfterASalvage) {
  Flush();
  const std::string table = FileEndingWith(dir_, ".sst");
  ASSERT_NE(table, "");
  Damage(table, 0.3);  // inside job-a's rooms
  ExpectOpenOrReplayNamesTheSalvage();
  ExpectVerifyAndSalvage();
}

TEST_F(JournalCheckTest, LogDamagedInTheMiddleIsNamedAndSalvaged) {
  const std::string log = FileEndingWith(dir_, ".log");
  ASSERT_NE(log, "");
  Damage(log, 0.3);  // inside job-a's rooms; job-b is at the end
  ExpectOpenOrReplayNamesTheSalvage();
  ExpectVerifyAndSalvage();
}

TEST_F(JournalCheckTest, SalvageRefusesAJournalInUse) {
  absl::StatusOr<std::unique_ptr<Journal>> open = OpenRocksDbJournal(dir_);
  ASSERT_TRUE(open.ok());
  absl::StatusOr<SalvageReport> report = SalvageJournal(dir_);
  EXPECT_TRUE(absl::IsFailedPrecondition(report.status())) << report.status();
}

TEST(CheckJobEntriesTest, NamesTheFirstLostRoomOrEvent) {
  v1::JobRecord sealed;
  sealed.set_sealed(true);
  sealed.set_rooms(3);
  EXPECT_TRUE(CheckJobEntries("j", &sealed, {0, 1, 2}, {1, 2}).ok());
  EXPECT_THAT(CheckJobEntries("j", &sealed, {0, 2}, {}).message(), HasSubstr("room 1 of 3"));
  EXPECT_THAT(CheckJobEntries("j", &sealed, {0, 1, 2}, {1, 3}).message(), HasSubstr("event 2"));
  EXPECT_THAT(CheckJobEntries("j", nullptr, {0}, {}).message(), HasSubstr("record is lost"));
  v1::JobRecord open;  // unsealed: the rooms after a gap are resent by the client
  open.set_rooms(3);
  EXPECT_TRUE(CheckJobEntries("j", &open, {0, 2}, {}).ok());
}

}  // namespace
}  // namespace hl::coordinator
