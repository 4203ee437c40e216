#include "coordinator/journal.h"

#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "coordinator/journal_families.h"
#include "core/base/env.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "rocksdb/cache.h"
#include "rocksdb/db.h"
#include "rocksdb/filter_policy.h"
#include "rocksdb/options.h"
#include "rocksdb/table.h"
#include "rocksdb/write_batch.h"

namespace hl::coordinator {
namespace {

// What an operator does about a damaged journal.
absl::Status WithSalvageHint(const absl::Status& s, absl::string_view dir) {
  if (!absl::IsDataLoss(s)) return s;
  return absl::DataLossError(absl::StrCat(
      s.message(), "; `hyperlayout journal verify --state ", dir,
      "` says which jobs are damaged, `hyperlayout journal salvage --state ", dir,
      "` keeps every readable entry (the damaged jobs are then failed, the others resume)"));
}

absl::Status Corrupt(absl::string_view key) {
  return absl::DataLossError(absl::StrCat("journal: entry '", key, "' cannot be parsed"));
}

constexpr absl::string_view kProbeKey = "p/probe";

// The free space below which the journal takes no write. RocksDB must never see a full disk: a
// failed write-ahead-log append leaves its writer in a state where the next write aborts the
// process. The reserve covers two memtables' flushes (4 MB each), the log and the manifest.
constexpr uint64_t kReserveBytes = uint64_t{16} << 20;
constexpr size_t kMemtableBytes = size_t{4} << 20;
constexpr size_t kBlockCacheBytes = size_t{4} << 20;
constexpr uint64_t kMaxLogBytes = uint64_t{32} << 20;
constexpr uint64_t kSpaceCheckBytes = uint64_t{256} << 10;  // written between two checks

std::string JobKey(absl::string_view job_id) { return absl::StrCat("j/", job_id); }
std::string DamagedKey(absl::string_view job_id) { return absl::StrCat("d/", job_id); }
std::string HyperDoneKey(uint64_t prior_version, absl::string_view key) {
  return absl::StrFormat("h/%020d/%s", prior_version, key);
}
std::string RoomKey(absl::string_view job_id, int room_index) {
  return absl::StrFormat("r/%s/%010d", job_id, room_index);
}
std::string EventKey(absl::string_view job_id, uint64_t sequence) {
  return absl::StrFormat("e/%s/%016d", job_id, sequence);
}
// '/' + 1 is '0': [kind/job/, kind/job0) holds the job's numbered entries (and those of any job
// whose id extends "job/", which readers filter out).
std::pair<std::string, std::string> NumberedRange(char kind, absl::string_view job_id) {
  return {absl::StrCat(std::string(1, kind), "/", job_id, "/"),
          absl::StrCat(std::string(1, kind), "/", job_id, "0")};
}

// A journal as an ordered map of keys to values: the entries' encoding is here once, the storage
// in the subclasses.
class KeyValueJournal : public Journal {
 public:
  absl::Status PutJob(const v1::JobRecord& job) override {
    return Put(JobKey(job.job_id()), job.SerializeAsString());
  }
  absl::Status PutRoom(absl::string_view job_id, int room_index,
                       const v1::JournalRoom& room) override {
    return Put(RoomKey(job_id, room_index), room.SerializeAsString());
  }
  absl::Status PutEvent(absl::string_view job_id, const v1::JobEvent& event) override {
    return Put(EventKey(job_id, event.sequence()), event.SerializeAsString());
  }
  absl::Status PutRooms(absl::string_view job_id, int first_index,
                        const std::vector<const v1::JournalRoom*>& rooms) override {
    std::vector<std::pair<std::string, std::string>> entries;
    entries.reserve(rooms.size());
    for (size_t i = 0; i < rooms.size(); ++i) {
      entries.emplace_back(RoomKey(job_id, first_index + static_cast<int>(i)),
                           rooms[i]->SerializeAsString());
    }
    return PutAll(entries);
  }
  absl::Status PutEvents(absl::string_view job_id,
                         const std::vector<const v1::JobEvent*>& events) override {
    std::vector<std::pair<std::string, std::string>> entries;
    entries.reserve(events.size());
    for (const v1::JobEvent* event : events) {
      entries.emplace_back(EventKey(job_id, event->sequence()), event->SerializeAsString());
    }
    return PutAll(entries);
  }
  absl::Status PutAttempts(absl::string_view job_id, int unit, int attempts) override {
    return Put(absl::StrFormat("a/%s/%010d", job_id, unit), absl::StrCat(attempts));
  }
  absl::Status PutHyperDone(const v1::HyperDoneRecord& record) override {
    return Put(HyperDoneKey(record.prior_version(), record.key()), record.SerializeAsString());
  }
  absl::Status DeleteHyperDone(const std::vector<HyperRecordKey>& records) override {
    std::vector<std::string> keys;
    keys.reserve(records.size());
    for (const HyperRecordKey& r : records) keys.push_back(HyperDoneKey(r.prior_version, r.key));
    return Erase(absl::StrCat(records.size(), " hyper-relation records"), {}, keys);
  }
  absl::Status DeleteJob(absl::string_view job_id) override {
    std::vector<std::pair<std::string, std::string>> ranges;
    for (char kind : {'r', 'e', 'a'}) ranges.push_back(NumberedRange(kind, job_id));
    return Erase(absl::StrCat("job ", job_id), ranges, {JobKey(job_id), DamagedKey(job_id)});
  }

 protected:
  virtual absl::Status Put(const std::string& key, const std::string& value) = 0;
  // The entries in one write (a no-op when empty).
  virtual absl::Status PutAll(const std::vector<std::pair<std::string, std::string>>& entries) = 0;
  // Deletes the keys and the key ranges [first, second) (`what`, for messages: "job <id>").
  virtual absl::Status Erase(absl::string_view what,
                             const std::vector<std::pair<std::string, std::string>>& ranges,
                             const std::vector<std::string>& keys) = 0;
};

// Thread-safe: writes are serialised by mu_ (the scheduler writes from one thread anyway); reads
// go to RocksDB directly, which is thread-safe.
class RocksDbJournal final : public KeyValueJournal {
 public:
  RocksDbJournal(std::string dir, JournalDb db)
      : dir_(std::move(dir)), journal_(std::move(db)), db_(journal_.db()) {}

  absl::Status Flush() override { return journal_.FlushAll(); }

  absl::Status Resume() override {
    {
      hl::base::MutexLock lock(&mu_);
      if (failed_.ok()) return absl::OkStatus();
      // A write RocksDB itself failed is not retried in this process (see kReserveBytes): the
      // journal stays failed until a restart, which replays what it holds.
      if (!refused_for_space_) return failed_;
      if (absl::Status space = CheckSpace(0); !space.ok()) return space;
      failed_ = absl::OkStatus();
      refused_for_space_ = false;
    }
    return Put(std::string(kProbeKey), "1");
  }

  absl::Status Scan(absl::string_view begin, absl::string_view end,
                    const EntryFn& entry) const override {
    for (const JournalSegment& segment : JournalSegments(begin, end)) {
      rocksdb::ReadOptions read;
      const rocksdb::Slice upper(segment.end);
      if (!segment.end.empty()) read.iterate_upper_bound = &upper;
      std::unique_ptr<rocksdb::Iterator> it(
          db_->NewIterator(read, journal_.handle(segment.family)));
      for (it->Seek(segment.begin); it->Valid(); it->Next()) {
        const rocksdb::Slice key = it->key(), value = it->value();
        if (!entry(absl::string_view(key.data(), key.size()),
                   absl::string_view(value.data(), value.size()))) {
          return WithSalvageHint(JournalRocksStatus(it->status(), "journal: read"), dir_);
        }
      }
      HL_RETURN_IF_ERROR(WithSalvageHint(JournalRocksStatus(it->status(), "journal: read"), dir_));
    }
    return absl::OkStatus();
  }

  // A point read: the tables' bloom filters skip those without the key, which an iterator over
  // every table cannot.
  absl::Status Get(absl::string_view key, std::string* value) const override {
    const rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), journal_.handle_of(key),
                                       rocksdb::Slice(key.data(), key.size()), value);
    if (s.IsNotFound()) return absl::NotFoundError(absl::StrCat("journal: no entry '", key, "'"));
    return WithSalvageHint(JournalRocksStatus(s, "journal: read"), dir_);
  }

 protected:
  absl::Status Put(const std::string& key, const std::string& value) override {
    return PutAll({{key, value}});
  }

  absl::Status PutAll(const std::vector<std::pair<std::string, std::string>>& entries) override {
    if (entries.empty()) return absl::OkStatus();
    hl::base::MutexLock lock(&mu_);
    if (!failed_.ok()) return failed_;
    size_t bytes = 0;
    for (const auto& [key, value] : entries) bytes += key.size() + value.size();
    if (bytes_since_check_ + bytes >= kSpaceCheckBytes) {
      bytes_since_check_ = 0;
      if (absl::Status space = CheckSpace(bytes); !space.ok()) {
        failed_ = space;
        refused_for_space_ = true;
        return failed_;
      }
    }
    bytes_since_check_ += bytes;
    rocksdb::WriteBatch batch;
    for (const auto& [key, value] : entries) {
      if (rocksdb::Status s = batch.Put(journal_.handle_of(key), key, value); !s.ok()) {
        return JournalRocksStatus(s, absl::StrCat("journal: put ", key));
      }
    }
    rocksdb::WriteOptions options;
    options.sync = false;
    const std::string what = entries.size() == 1 ? absl::StrCat("journal: put ", entries[0].first)
                                                 : absl::StrCat("journal: put ", entries.size(),
                                                                " entries from ", entries[0].first);
    absl::Status written = JournalRocksStatus(db_->Write(options, &batch), what);
    if (!written.ok()) failed_ = written;
    return written;
  }

  absl::Status Erase(absl::string_view what_deleted,
                     const std::vector<std::pair<std::string, std::string>>& ranges,
                     const std::vector<std::string>& keys) override {
    hl::base::MutexLock lock(&mu_);
    if (!failed_.ok()) return failed_;
    rocksdb::WriteBatch batch;
    for (const auto& [begin, end] : ranges)
      batch.DeleteRange(journal_.handle_of(begin), begin, end);
    for (const std::string& key : keys) batch.Delete(journal_.handle_of(key), key);
    const std::string what = absl::StrCat("journal: delete ", what_deleted);
    absl::Status deleted = JournalRocksStatus(db_->Write(rocksdb::WriteOptions(), &batch), what);
    if (!deleted.ok()) {
      failed_ = deleted;
      return deleted;
    }
    for (const auto& [begin, end] : ranges) {
      const rocksdb::Slice from(begin), to(end);
      HL_RETURN_IF_ERROR(JournalRocksStatus(
          db_->CompactRange(rocksdb::CompactRangeOptions(), journal_.handle_of(begin), &from, &to),
          what));
    }
    return absl::OkStatus();
  }

 private:
  // ResourceExhausted when the journal's file system has less than the reserve (and `bytes`)
  // free.
  absl::Status CheckSpace(size_t bytes) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    const std::optional<uint64_t> free = base::FreeBytes(dir_);
    if (!free.has_value()) return absl::OkStatus();  // unknown: let RocksDB try
    const uint64_t free_bytes = *free;
    if (free_bytes >= kReserveBytes + bytes + kSpaceCheckBytes) return absl::OkStatus();
    return absl::ResourceExhaustedError(absl::StrCat("journal '", dir_, "': ", free_bytes,
                                                     " bytes free, below the reserve of ",
                                                     kReserveBytes, " bytes (disk full?)"));
  }

  const std::string dir_;
  mutable hl::base::Mutex mu_;
  JournalDb journal_;
  rocksdb::DB* const db_;
  absl::Status failed_ ABSL_GUARDED_BY(mu_);
  bool refused_for_space_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t bytes_since_check_ ABSL_GUARDED_BY(mu_) = kSpaceCheckBytes;  // check the first write
};

class MemoryJournal final : public KeyValueJournal {
 public:
  absl::Status Scan(absl::string_view begin, absl::string_view end,
                    const EntryFn& entry) const override {
    hl::base::MutexLock lock(&mu_);
    for (auto it = entries_.lower_bound(begin);
         it != entries_.end() && (end.empty() || it->first < end); ++it) {
      if (!entry(it->first, it->second)) break;
    }
    return absl::OkStatus();
  }

 protected:
  absl::Status Put(const std::string& key, const std::string& value) override {
    hl::base::MutexLock lock(&mu_);
    entries_[key] = value;
    return absl::OkStatus();
  }
  absl::Status PutAll(const std::vector<std::pair<std::string, std::string>>& entries) override {
    hl::base::MutexLock lock(&mu_);
    for (const auto& [key, value] : entries) entries_[key] = value;
    return absl::OkStatus();
  }
  absl::Status Erase(absl::string_view,
                     const std::vector<std::pair<std::string, std::string>>& ranges,
                     const std::vector<std::string>& keys) override {
    hl::base::MutexLock lock(&mu_);
    for (const auto& [begin, end] : ranges) {
      entries_.erase(entries_.lower_bound(begin), entries_.lower_bound(end));
    }
    for (const std::string& key : keys) entries_.erase(key);
    return absl::OkStatus();
  }

 private:
  mutable hl::base::Mutex mu_;
  std::map<std::string, std::string, std::less<>> entries_ ABSL_GUARDED_BY(mu_);
};

}  // namespace

absl::Status Journal::ReplayRange(absl::string_view begin, absl::string_view end,
                                  const Visitor& visitor) const {
  absl::Status stopped;
  HL_RETURN_IF_ERROR(Scan(begin, end, [&](absl::string_view key, absl::string_view value) {
    absl::Status decoded = DecodeJournalEntry(key, value, visitor);
    if (decoded.ok()) return true;
    if (!visitor.corrupt) {
      stopped = std::move(decoded);
      return false;
    }
    visitor.corrupt(std::string(key), decoded);
    return true;
  }));
  return stopped;
}

absl::Status Journal::Replay(const Visitor& visitor) const { return ReplayRange("", "", visitor); }

absl::Status Journal::ReplayJobs(const Visitor& visitor) const {
  for (absl::string_view kind : {"d", "h", "j"}) {
    HL_RETURN_IF_ERROR(ReplayRange(absl::StrCat(kind, "/"), absl::StrCat(kind, "0"), visitor));
  }
  return absl::OkStatus();
}

absl::Status Journal::ReplayJob(absl::string_view job_id, const Visitor& visitor) const {
  // Only this job's entries: a job whose id extends "<job_id>/" shares the key prefix.
  const std::string id(job_id);
  Visitor own = visitor;
  if (visitor.room) {
    own.room = [&](const std::string& job, int index, v1::JournalRoom room) {
      if (job == id) visitor.room(job, index, std::move(room));
    };
  }
  if (visitor.event) {
    own.event = [&](const std::string& job, v1::JobEvent event) {
      if (job == id) visitor.event(job, std::move(event));
    };
  }
  if (visitor.attempts) {
    own.attempts = [&](const std::string& job, int unit, int attempts) {
      if (job == id) visitor.attempts(job, unit, attempts);
    };
  }
  for (char kind : {'r', 'e', 'a'}) {
    const auto [begin, end] = NumberedRange(kind, job_id);
    HL_RETURN_IF_ERROR(ReplayRange(begin, end, own));
  }
  return absl::OkStatus();
}

absl::Status Journal::PutRooms(absl::string_view job_id, int first_index,
                               const std::vector<const v1::JournalRoom*>& rooms) {
  for (size_t i = 0; i < rooms.size(); ++i) {
    HL_RETURN_IF_ERROR(PutRoom(job_id, first_index + static_cast<int>(i), *rooms[i]));
  }
  return absl::OkStatus();
}

absl::Status Journal::PutEvents(absl::string_view job_id,
                                const std::vector<const v1::JobEvent*>& events) {
  for (const v1::JobEvent* event : events) HL_RETURN_IF_ERROR(PutEvent(job_id, *event));
  return absl::OkStatus();
}

absl::Status Journal::Get(absl::string_view key, std::string* value) const {
  bool found = false;
  HL_RETURN_IF_ERROR(Scan(key, absl::StrCat(key, std::string(1, '\0')),
                          [&](absl::string_view, absl::string_view stored) {
                            value->assign(stored.data(), stored.size());
                            found = true;
                            return false;
                          }));
  if (!found) return absl::NotFoundError(absl::StrCat("journal: no entry '", key, "'"));
  return absl::OkStatus();
}

absl::StatusOr<v1::JobRecord> Journal::GetJob(absl::string_view job_id) const {
  const std::string key = JobKey(job_id);
  std::string value;
  if (absl::Status read = Get(key, &value); !read.ok()) {
    if (!absl::IsNotFound(read)) return read;
    return absl::NotFoundError(absl::StrCat("journal: job '", job_id, "' has no record"));
  }
  v1::JobRecord record;
  if (!record.ParseFromString(value)) return Corrupt(key);
  return record;
}

absl::StatusOr<v1::JournalRoom> Journal::GetRoom(absl::string_view job_id, int room_index) const {
  const std::string key = RoomKey(job_id, room_index);
  std::string value;
  if (absl::Status read = Get(key, &value); !read.ok()) {
    if (!absl::IsNotFound(read)) return read;
    return absl::NotFoundError(
        absl::StrCat("journal: job '", job_id, "' has no room ", room_index));
  }
  v1::JournalRoom room;
  if (!room.ParseFromString(value)) return Corrupt(key);
  return room;
}

absl::StatusOr<std::vector<v1::JobEvent>> Journal::ReadEvents(absl::string_view job_id,
                                                              uint64_t from, size_t max) const {
  std::vector<v1::JobEvent> events;
  if (max == 0) return events;
  const std::string id(job_id);
  Visitor visitor;
  visitor.event = [&](const std::string& job, v1::JobEvent event) {
    if (job == id) events.push_back(std::move(event));
  };
  absl::Status decoded;
  HL_RETURN_IF_ERROR(Scan(EventKey(job_id, std::max<uint64_t>(from, 1)),
                          NumberedRange('e', job_id).second,
                          [&](absl::string_view key, absl::string_view value) {
                            decoded = DecodeJournalEntry(key, value, visitor);
                            return decoded.ok() && events.size() < max;
                          }));
  HL_RETURN_IF_ERROR(decoded);
  return events;
}

absl::Status DecodeJournalEntry(absl::string_view key, absl::string_view value,
                                const Journal::Visitor& visitor) {
  if (key == kProbeKey) return absl::OkStatus();  // written by Resume(), carries nothing
  if (absl::StartsWith(key, "j/")) {
    v1::JobRecord job;
    if (!job.ParseFromArray(value.data(), static_cast<int>(value.size()))) return Corrupt(key);
    // A record is its key's job's: one naming another job is damaged bytes.
    if (job.job_id() != key.substr(2)) {
      return absl::DataLossError(absl::StrCat("journal: entry '", key, "' is a record of job '",
                                              absl::CHexEscape(job.job_id()), "'"));
    }
    if (visitor.job) visitor.job(job);
    return absl::OkStatus();
  }
  if (absl::StartsWith(key, "d/") && key.size() > 2) {
    if (visitor.damaged) visitor.damaged(std::string(key.substr(2)), std::string(value));
    return absl::OkStatus();
  }
  if (absl::StartsWith(key, "h/")) {
    v1::HyperDoneRecord record;
    if (!record.ParseFromArray(value.data(), static_cast<int>(value.size()))) return Corrupt(key);
    if (visitor.hyper) visitor.hyper(record);
    return absl::OkStatus();
  }
  // <tag>/<job>/<number>: the job id may contain '/', the number is after the last one.
  const size_t last = key.rfind('/');
  if (key.size() < 4 || key[1] != '/' || last == absl::string_view::npos || last <= 2)
    return Corrupt(key);
  const std::string job_id(key.substr(2, last - 2));
  int64_t number = 0;
  if (!absl::SimpleAtoi(key.substr(last + 1), &number)) return Corrupt(key);
  switch (key[0]) {
    case 'r': {
      v1::JournalRoom room;
      if (!room.ParseFromArray(value.data(), static_cast<int>(value.size()))) return Corrupt(key);
      if (visitor.room) visitor.room(job_id, static_cast<int>(number), std::move(room));
      return absl::OkStatus();
    }
    case 'e': {
      v1::JobEvent event;
      if (!event.ParseFromArray(value.data(), static_cast<int>(value.size()))) return Corrupt(key);
      if (visitor.event) visitor.event(job_id, std::move(event));
      return absl::OkStatus();
    }
    case 'a': {
      int attempts = 0;
      if (!absl::SimpleAtoi(value, &attempts)) return Corrupt(key);
      if (visitor.attempts) visitor.attempts(job_id, static_cast<int>(number), attempts);
      return absl::OkStatus();
    }
    default:
      return Corrupt(key);
  }
}

std::string JobOfJournalKey(absl::string_view key) {
  if (key.size() < 3 || key[1] != '/' || key[0] == 'h') return "";
  if (key[0] == 'j' || key[0] == 'd') return std::string(key.substr(2));
  const size_t last = key.rfind('/');
  return last > 2 ? std::string(key.substr(2, last - 2)) : "";
}

absl::Status CheckJobEntries(const std::string& job_id, const v1::JobRecord* record,
                             const std::vector<int>& room_indices,
                             const std::vector<uint64_t>& sequences) {
  if (record == nullptr) {
    return absl::DataLossError(absl::StrCat("journal: job '", job_id, "': its record is lost (",
                                            room_indices.size(), " rooms and ", sequences.size(),
                                            " events remain)"));
  }
  if (record->sealed()) {
    int whole = 0;  // rooms 0 .. whole - 1 are there
    while (whole < static_cast<int>(room_indices.size()) && room_indices[whole] == whole) ++whole;
    if (whole < record->rooms()) {
      return absl::DataLossError(absl::StrCat("journal: job '", job_id, "': room ", whole, " of ",
                                              record->rooms(), " is lost"));
    }
  }
  const bool finished = record->state() == v1::JOB_DONE || record->state() == v1::JOB_FAILED ||
                        record->state() == v1::JOB_CANCELLED;
  if (finished && record->rooms() > 0 && sequences.empty()) {
    return absl::DataLossError(absl::StrCat("journal: job '", job_id, "': its events are lost"));
  }
  for (size_t i = 0; i < sequences.size(); ++i) {
    if (sequences[i] != i + 1) {
      return absl::DataLossError(
          absl::StrCat("journal: job '", job_id, "': event ", i + 1, " is lost"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<Journal>> OpenRocksDbJournal(const std::string& dir) {
  rocksdb::Options options;
  options.create_if_missing = true;
  options.max_background_jobs = 1;
  options.write_buffer_size = kMemtableBytes;
  // Rooms and events have families of their own (coordinator/journal_families.h), whose tables
  // move down the levels without being rewritten: a table is compressed once, when it is flushed.
  options.compression = rocksdb::kLZ4Compression;
  // The write-ahead log is kept until every family has flushed what it logged: the default
  // family, written rarely, is flushed once the log reaches this, which bounds a restart's replay.
  options.max_total_wal_size = kMaxLogBytes;
  // The journal's memory is bounded whatever its size on disk: index and filter blocks live in a
  // small block cache instead of staying with every open table. They are partitioned (4 KB
  // partitions under a small pinned top level), so a read loads the partition it needs: a whole
  // table's index, hundreds of KB in a journal of millions of rooms, would be read again and
  // again from disk once the tables' indexes outgrow the cache.
  rocksdb::BlockBasedTableOptions table;
  table.block_cache = rocksdb::NewLRUCache(kBlockCacheBytes);
  table.cache_index_and_filter_blocks = true;
  table.cache_index_and_filter_blocks_with_high_priority = true;
  table.index_type = rocksdb::BlockBasedTableOptions::kTwoLevelIndexSearch;
  table.partition_filters = true;
  table.metadata_block_size = 4096;
  table.pin_top_level_index_and_filter = true;
  table.filter_policy.reset(rocksdb::NewBloomFilterPolicy(10));
  options.table_factory.reset(rocksdb::NewBlockBasedTableFactory(table));
  options.paranoid_checks = true;
  // A record cut by a crash at the end of the log is dropped (it was never acknowledged); damage
  // anywhere else stops the open instead of silently dropping what follows it.
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  absl::StatusOr<JournalDb> db = JournalDb::Open(dir, options, /*read_only=*/false);
  if (!db.ok()) return WithSalvageHint(db.status(), dir);
  return std::unique_ptr<Journal>(new RocksDbJournal(dir, *std::move(db)));
}

std::unique_ptr<Journal> NewMemoryJournal() { return std::make_unique<MemoryJournal>(); }

}  // namespace hl::coordinator
