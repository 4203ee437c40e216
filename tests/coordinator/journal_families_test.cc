// The journal's column families: rooms and events each in their own, the key space cut where the
// family changes, a journal from before the families moved into them on open, and a job's rooms
// written in order flushed into tables that compactions move down without rewriting.
#include "coordinator/journal_families.h"

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "coordinator/journal.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "rocksdb/statistics.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::coordinator {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;

// A journal folder in the running test's scratch folder (removed when the test passes).
std::string FreshDir(const std::string& name) { return testing::ScratchDir(name) + "/journal"; }

TEST(JournalFamiliesTest, KeysGoToTheFamilyOfTheirKind) {
  EXPECT_EQ(JournalFamilyOf("r/job/0000000001"), JournalFamily::kRooms);
  EXPECT_EQ(JournalFamilyOf("e/job/0000000000000001"), JournalFamily::kEvents);
  for (const char* key : {"j/job", "a/job/0000000001", "d/job", "h/1/key", "p/probe", "x", ""}) {
    EXPECT_EQ(JournalFamilyOf(key), JournalFamily::kDefault) << key;
  }
}

TEST(JournalFamiliesTest, SegmentsCoverTheRangeInKeyOrderCutAtTheFamilies) {
  std::vector<std::string> all;
  for (const JournalSegment& s : JournalSegments("", "")) {
    all.push_back(absl::StrCat(static_cast<int>(s.family), "[", s.begin, ",", s.end, ")"));
  }
  EXPECT_THAT(all, ElementsAre("0[,e)", "2[e,f)", "0[f,r)", "1[r,s)", "0[s,)"));

  // One job's events: the events family alone, cut to the range.
  std::vector<JournalSegment> events = JournalSegments("e/job/", "e/job0");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].family, JournalFamily::kEvents);
  EXPECT_EQ(events[0].begin, "e/job/");
  EXPECT_EQ(events[0].end, "e/job0");

  // From inside the default family's middle part to the end.
  std::vector<JournalSegment> tail = JournalSegments("j/", "");
  ASSERT_EQ(tail.size(), 3u);
  EXPECT_EQ(tail[0].family, JournalFamily::kDefault);
  EXPECT_EQ(tail[0].begin, "j/");
  EXPECT_EQ(tail[0].end, "r");
  EXPECT_EQ(tail[1].family, JournalFamily::kRooms);
  EXPECT_EQ(tail[2].family, JournalFamily::kDefault);
  EXPECT_EQ(tail[2].end, "");
}

// A scan over the whole journal returns every kind's entries in bytewise key order, whichever
// family holds them.
TEST(JournalFamiliesTest, ScanOfEverythingIsInKeyOrderAcrossFamilies) {
  const std::string dir = FreshDir("hl_journal_families_scan");
  absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir);
  ASSERT_TRUE(journal.ok()) << journal.status();
  v1::JobRecord record;
  record.set_job_id("job");
  ASSERT_TRUE((*journal)->PutJob(record).ok());
  ASSERT_TRUE((*journal)->PutRoom("job", 0, v1::JournalRoom()).ok());
  v1::JobEvent event;
  event.set_sequence(1);
  ASSERT_TRUE((*journal)->PutEvent("job", event).ok());
  ASSERT_TRUE((*journal)->PutAttempts("job", 0, 2).ok());
  std::vector<std::string> keys;
  ASSERT_TRUE((*journal)
                  ->Scan("", "",
                         [&](absl::string_view key, absl::string_view) {
                           keys.emplace_back(key);
                           return true;
                         })
                  .ok());
  EXPECT_THAT(
      keys, ElementsAre("a/job/0000000000", "e/job/0000000000000001", "j/job", "r/job/0000000000"));
}

// A journal written before the families (every key in the default family) is moved into them
// when opened: its rooms and events are read back, and the default family keeps none of them.
TEST(JournalFamiliesTest, AJournalFromBeforeTheFamiliesIsMovedIntoThemOnOpen) {
  const std::string dir = FreshDir("hl_journal_families_legacy");
  std::map<std::string, std::string> written;
  {
    rocksdb::Options options;
    options.create_if_missing = true;
    rocksdb::DB* raw = nullptr;
    ASSERT_TRUE(rocksdb::DB::Open(options, dir, &raw).ok());
    std::unique_ptr<rocksdb::DB> db(raw);
    v1::JobRecord record;
    record.set_job_id("old");
    record.set_sealed(true);
    record.set_rooms(3);
    written["j/old"] = record.SerializeAsString();
    for (int i = 0; i < 3; ++i) {
      v1::JournalRoom room;
      room.set_file(absl::StrCat("room-", i, ".json"));
      written[absl::StrFormat("r/old/%010d", i)] = room.SerializeAsString();
      v1::JobEvent event;
      event.set_sequence(static_cast<uint64_t>(i) + 1);
      event.mutable_room()->set_room_id(absl::StrCat("room-", i));
      written[absl::StrFormat("e/old/%016d", i + 1)] = event.SerializeAsString();
    }
    for (const auto& [key, value] : written) {
      ASSERT_TRUE(db->Put(rocksdb::WriteOptions(), key, value).ok());
    }
    ASSERT_TRUE(db->Close().ok());
  }
  {
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(dir);
    ASSERT_TRUE(journal.ok()) << journal.status();
    std::map<std::string, std::string> read;
    ASSERT_TRUE((*journal)
                    ->Scan("", "",
                           [&](absl::string_view key, absl::string_view value) {
                             read.emplace(key, value);
                             return true;
                           })
                    .ok());
    EXPECT_EQ(read, written);
    absl::StatusOr<v1::JournalRoom> room = (*journal)->GetRoom("old", 2);
    ASSERT_TRUE(room.ok()) << room.status();
    EXPECT_EQ(room->file(), "room-2.json");
    absl::StatusOr<std::vector<v1::JobEvent>> events = (*journal)->ReadEvents("old", 1, 10);
    ASSERT_TRUE(events.ok()) << events.status();
    EXPECT_EQ(events->size(), 3u);
  }
  absl::StatusOr<JournalDb> db = JournalDb::Open(dir, rocksdb::Options(), /*read_only=*/true);
  ASSERT_TRUE(db.ok()) << db.status();
  std::unique_ptr<rocksdb::Iterator> it(
      db->db()->NewIterator(rocksdb::ReadOptions(), db->handle(JournalFamily::kDefault)));
  std::vector<std::string> left;
  for (it->SeekToFirst(); it->Valid(); it->Next()) left.push_back(it->key().ToString());
  EXPECT_THAT(left, ElementsAre("j/old"));
}

// Rooms and events written in key order, many memtables' worth: the tables they are flushed
// into overlap nothing below them, so compactions move them down without rewriting (in one
// family, every compaction into level 1 rewrote the job's rooms already there).
TEST(JournalFamiliesTest, RoomsAndEventsInOrderAreMovedDownNotRewritten) {
  const std::string dir = FreshDir("hl_journal_families_moves");
  rocksdb::Options options;
  options.create_if_missing = true;
  options.write_buffer_size = 256 << 10;
  options.level0_file_num_compaction_trigger = 2;
  options.max_bytes_for_level_base = 1 << 20;
  options.target_file_size_base = 256 << 10;
  options.statistics = rocksdb::CreateDBStatistics();
  absl::StatusOr<JournalDb> db = JournalDb::Open(dir, options, /*read_only=*/false);
  ASSERT_TRUE(db.ok()) << db.status();
  const std::string value(1000, 'x');
  uint64_t user_bytes = 0;
  for (int i = 0; i < 8000; ++i) {
    const std::string room = absl::StrFormat("r/job/%010d", i);
    const std::string event = absl::StrFormat("e/job/%016d", i + 1);
    for (const std::string& key : {room, event}) {
      ASSERT_TRUE(db->db()->Put(rocksdb::WriteOptions(), db->handle_of(key), key, value).ok());
      user_bytes += key.size() + value.size();
    }
  }
  ASSERT_TRUE(db->FlushAll().ok());
  // Until no family has a compaction pending or running (at most 30 s).
  for (int i = 0; i < 3000; ++i) {
    uint64_t busy = 0;
    for (JournalFamily f :
         {JournalFamily::kDefault, JournalFamily::kRooms, JournalFamily::kEvents}) {
      uint64_t pending = 0, running = 0;
      ASSERT_TRUE(db->db()->GetIntProperty(db->handle(f),
                                           rocksdb::DB::Properties::kCompactionPending, &pending));
      ASSERT_TRUE(db->db()->GetIntProperty(
          db->handle(f), rocksdb::DB::Properties::kNumRunningCompactions, &running));
      busy += pending + running;
    }
    if (busy == 0) break;
    absl::SleepFor(absl::Milliseconds(10));
  }
  std::vector<rocksdb::LiveFileMetaData> files;
  db->db()->GetLiveFilesMetaData(&files);
  int below = 0;  // tables past level 0: compactions did move them down
  for (const auto& file : files) below += file.level > 0 ? 1 : 0;
  EXPECT_GT(below, 0);
  const uint64_t rewritten = options.statistics->getTickerCount(rocksdb::COMPACT_WRITE_BYTES);
  // Some compactions may merge a flush's small tail; the job's data is not rewritten again.
  EXPECT_LT(rewritten, user_bytes / 4) << "compactions wrote " << rewritten << " bytes for "
                                       << user_bytes << " bytes of rooms and events";
}

}  // namespace
}  // namespace hl::coordinator
