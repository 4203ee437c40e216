#include "coordinator/journal_check.h"

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "coordinator/journal.h"
#include "coordinator/journal_families.h"
#include "rocksdb/db.h"
#include "rocksdb/env.h"
#include "rocksdb/options.h"
#include "rocksdb/write_batch.h"

namespace hl::coordinator {
namespace {

namespace fs = std::filesystem;

absl::Status FromRocks(const rocksdb::Status& s, absl::string_view what) {
  if (s.ok()) return absl::OkStatus();
  if (s.IsCorruption()) return absl::DataLossError(absl::StrCat(what, ": ", s.ToString()));
  if (s.IsIOError()) return absl::UnavailableError(absl::StrCat(what, ": ", s.ToString()));
  return absl::InternalError(absl::StrCat(what, ": ", s.ToString()));
}

// The entry kinds of coordinator/journal.h, in key order.
constexpr absl::string_view kKinds = "adehjpr";

// Where to go on after a damaged part that follows `last` (the last entry read), trying harder
// each `level`: the rest of that job's entries of that kind, then the next kinds. Empty: give up.
std::string SkipTarget(const std::string& last, int level) {
  size_t next = static_cast<size_t>(level) + 1;  // damage before the first entry: the next kinds
  if (!last.empty()) {
    if (level == 0) {
      const size_t slash = last.rfind('/');
      if (last[0] == 'j' || last[0] == 'd' || slash <= 1) return last + '\0';
      return last.substr(0, slash) + '0';  // just after "<kind>/<job>/..."
    }
    const size_t kind = kKinds.find(last[0]);
    next = (kind == absl::string_view::npos ? kKinds.size() : kind) + static_cast<size_t>(level);
  }
  if (next >= kKinds.size()) return "";
  return std::string(1, kKinds[next]) + "/";
}

struct Scan {
  std::map<std::string, v1::JobRecord> records;
  std::map<std::string, std::vector<int>> rooms;
  std::map<std::string, std::vector<uint64_t>> events;
  std::map<std::string, std::string> damaged;   // job -> why (the first reason found)
  std::map<std::string, std::string> salvaged;  // job -> why, recorded by an earlier salvage
  JournalCheck check;
};

// Opens `dir` read-only; a log damaged before its last record is reported and read past.
absl::StatusOr<JournalDb> OpenForInspection(const std::string& dir,
                                            std::vector<std::string>* damage) {
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "CURRENT", ec)) {
    return absl::NotFoundError(absl::StrCat("journal: no journal in '", dir, "'"));
  }
  rocksdb::Options options;
  options.paranoid_checks = true;
  options.wal_recovery_mode = rocksdb::WALRecoveryMode::kTolerateCorruptedTailRecords;
  absl::StatusOr<JournalDb> db = JournalDb::Open(dir, options, /*read_only=*/true);
  if (absl::IsDataLoss(db.status())) {
    damage->push_back(absl::StrCat("write-ahead log or manifest: ", db.status().message()));
    options.paranoid_checks = false;
    options.wal_recovery_mode = rocksdb::WALRecoveryMode::kSkipAnyCorruptedRecords;
    db = JournalDb::Open(dir, options, /*read_only=*/true);
  }
  return db;
}

// Reads every entry it can in key order into `scan`, handing each decodable one to `keep`
// (may be empty); a damaged part of a table is skipped past and named.
void ScanReadable(const JournalDb& db, Scan* scan,
                  const std::function<void(const rocksdb::Slice&, const rocksdb::Slice&)>& keep) {
  Journal::Visitor visitor;
  visitor.job = [&](const v1::JobRecord& r) { scan->records[r.job_id()] = r; };
  visitor.room = [&](const std::string& job, int index, const v1::JournalRoom&) {
    scan->rooms[job].push_back(index);
  };
  visitor.event = [&](const std::string& job, const v1::JobEvent& e) {
    scan->events[job].push_back(e.sequence());
  };
  visitor.damaged = [&](const std::string& job, const std::string& why) {
    scan->salvaged.emplace(job, why);
  };
  auto damage_job = [&](const std::string& job, const std::string& why) {
    if (!job.empty()) scan->damaged.emplace(job, why);
  };
  std::string last;  // the last entry read
  int level = 0;     // how far the current damage has been skipped
  // Each family's part of the key space in turn, in key order.
  for (const JournalSegment& segment : JournalSegments("", "")) {
    rocksdb::ReadOptions read;
    read.verify_checksums = true;
    read.fill_cache = false;
    const rocksdb::Slice upper(segment.end);
    if (!segment.end.empty()) read.iterate_upper_bound = &upper;
    rocksdb::ColumnFamilyHandle* family = db.handle(segment.family);
    std::unique_ptr<rocksdb::Iterator> it(db.db()->NewIterator(read, family));
    it->Seek(segment.begin);
    while (true) {
      for (; it->Valid(); it->Next()) {
        const std::string key = it->key().ToString();
        level = 0;
        last = key;
        ++scan->check.entries;
        const absl::Status decoded = DecodeJournalEntry(
            key, absl::string_view(it->value().data(), it->value().size()), visitor);
        if (!decoded.ok()) {
          damage_job(JobOfJournalKey(key), std::string(decoded.message()));
          scan->check.damage.push_back(std::string(decoded.message()));
          continue;
        }
        if (keep) keep(it->key(), it->value());
      }
      if (it->status().ok()) break;
      const std::string target = SkipTarget(last, level++);
      scan->check.damage.push_back(absl::StrCat(
          "entries after '", last.empty() ? "(the first)" : last, "' up to '",
          target.empty() ? "(the end)" : target, "' cannot be read: ", it->status().ToString()));
      // The job the damage starts in may have lost its last entries, which nothing else shows;
      // the jobs after it lost their first ones, which CheckJobEntries finds.
      damage_job(JobOfJournalKey(last), absl::StrCat("journal: entries after '", last,
                                                     "' are in a damaged part of a table"));
      // Past this family's part (or the last kind): the next part is read from its start.
      if (target.empty() || (!segment.end.empty() && target >= segment.end)) break;
      it.reset(db.db()->NewIterator(read, family));
      it->Seek(std::max(target, segment.begin));
    }
  }
}

// Each job's check, after the scan (CheckJobEntries, and what the scan found damaged).
void CheckJobs(Scan* scan) {
  std::map<std::string, bool> ids;
  for (const auto& [id, r] : scan->records) ids[id] = true;
  for (const auto& [id, r] : scan->rooms) ids[id] = true;
  for (const auto& [id, e] : scan->events) ids[id] = true;
  for (const auto& [id, why] : scan->damaged) ids[id] = true;
  for (const auto& [id, why] : scan->salvaged) ids[id] = true;
  for (const auto& [id, unused] : ids) {
    JournalJobCheck job;
    job.job_id = id;
    std::vector<int>& rooms = scan->rooms[id];
    std::vector<uint64_t>& events = scan->events[id];
    std::sort(rooms.begin(), rooms.end());
    std::sort(events.begin(), events.end());
    job.rooms = static_cast<int>(rooms.size());
    job.events = static_cast<int>(events.size());
    auto record = scan->records.find(id);
    const v1::JobRecord* r = record == scan->records.end() ? nullptr : &record->second;
    job.state = r ? v1::JobState_Name(r->state()) : "unknown";
    job.sealed = r && r->sealed();
    if (auto known = scan->salvaged.find(id); known != scan->salvaged.end()) {
      job.damage = known->second;
      job.salvaged = true;
    } else if (auto bad = scan->damaged.find(id); bad != scan->damaged.end()) {
      job.damage = bad->second;
    } else if (absl::Status whole = CheckJobEntries(id, r, rooms, events); !whole.ok()) {
      job.damage = std::string(whole.message());
      scan->damaged.emplace(id, job.damage);
    }
    scan->check.jobs.push_back(std::move(job));
  }
}

absl::Status WriteBatch(rocksdb::DB* db, rocksdb::WriteBatch* batch, const std::string& dir) {
  if (batch->Count() == 0) return absl::OkStatus();
  rocksdb::Status s = db->Write(rocksdb::WriteOptions(), batch);
  batch->Clear();
  return FromRocks(s, absl::StrCat("journal salvage: write '", dir, "'"));
}

}  // namespace

int JournalCheck::damaged_jobs() const {
  return static_cast<int>(std::count_if(
      jobs.begin(), jobs.end(), [](const auto& j) { return !j.damage.empty() && !j.salvaged; }));
}

absl::StatusOr<JournalCheck> VerifyJournal(const std::string& dir) {
  Scan scan;
  absl::StatusOr<JournalDb> db = OpenForInspection(dir, &scan.check.damage);
  if (!db.ok()) return db.status();
  if (rocksdb::Status s = db->db()->VerifyChecksum(); !s.ok()) {
    scan.check.damage.push_back(absl::StrCat("tables: ", s.ToString()));
  }
  ScanReadable(*db, &scan, nullptr);
  CheckJobs(&scan);
  return scan.check;
}

absl::StatusOr<SalvageReport> SalvageJournal(const std::string& dir) {
  // The journal's own lock: no coordinator may run on it while it is replaced.
  rocksdb::Env* env = rocksdb::Env::Default();
  rocksdb::FileLock* lock = nullptr;
  std::error_code ec;
  if (!fs::exists(fs::path(dir) / "CURRENT", ec)) {
    return absl::NotFoundError(absl::StrCat("journal: no journal in '", dir, "'"));
  }
  if (rocksdb::Status s = env->LockFile((fs::path(dir) / "LOCK").string(), &lock); !s.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("journal '", dir, "' is in use (stop the coordinator first): ", s.ToString()));
  }
  struct Unlock {
    rocksdb::Env* env;
    rocksdb::FileLock** lock;
    ~Unlock() {
      if (*lock) (void)env->UnlockFile(*lock);
    }
  } unlock{env, &lock};

  SalvageReport report;
  Scan scan;
  absl::StatusOr<JournalDb> source = OpenForInspection(dir, &scan.check.damage);
  if (!source.ok()) return source.status();
  if (rocksdb::Status s = source->db()->VerifyChecksum(); !s.ok()) {
    scan.check.damage.push_back(absl::StrCat("tables: ", s.ToString()));
  }

  const std::string fresh = dir + ".salvage";
  fs::remove_all(fresh, ec);
  rocksdb::Options options;
  options.create_if_missing = true;
  options.error_if_exists = true;
  absl::StatusOr<JournalDb> target = JournalDb::Open(fresh, options, /*read_only=*/false);
  if (!target.ok()) {
    return absl::Status(target.status().code(), absl::StrCat("journal salvage: create '", fresh,
                                                             "': ", target.status().message()));
  }
  rocksdb::WriteBatch batch;
  absl::Status written = absl::OkStatus();
  auto put = [&](const rocksdb::Slice& key, const rocksdb::Slice& value) {
    const absl::string_view k(key.data(), key.size());
    if (!batch.Put(target->handle_of(k), key, value).ok()) {
      written = absl::InternalError("journal salvage: batch");
    }
  };
  ScanReadable(*source, &scan, [&](const rocksdb::Slice& key, const rocksdb::Slice& value) {
    if (!written.ok()) return;
    put(key, value);
    ++report.kept;
    if (batch.GetDataSize() >= (size_t{4} << 20)) written = WriteBatch(target->db(), &batch, fresh);
  });
  CheckJobs(&scan);
  for (const auto& [job, why] : scan.damaged) put(absl::StrCat("d/", job), why);
  if (written.ok()) written = WriteBatch(target->db(), &batch, fresh);
  if (!written.ok()) return written;
  if (absl::Status flushed = target->FlushAll(); !flushed.ok()) {
    return absl::Status(flushed.code(),
                        absl::StrCat("journal salvage: '", fresh, "': ", flushed.message()));
  }
  if (absl::Status closed = target->Close(); !closed.ok()) {
    return absl::Status(closed.code(),
                        absl::StrCat("journal salvage: close '", fresh, "': ", closed.message()));
  }
  (void)source->Close();

  report.damaged_copy = absl::StrCat(dir, ".damaged-", std::time(nullptr));
  (void)env->UnlockFile(lock);
  lock = nullptr;
  fs::rename(dir, report.damaged_copy, ec);
  if (ec) {
    return absl::UnavailableError(absl::StrCat("journal salvage: move '", dir, "' to '",
                                               report.damaged_copy, "': ", ec.message()));
  }
  fs::rename(fresh, dir, ec);
  if (ec) {
    return absl::UnavailableError(absl::StrCat("journal salvage: move '", fresh, "' to '", dir,
                                               "': ", ec.message(), " (the damaged journal is in '",
                                               report.damaged_copy, "')"));
  }
  report.found = std::move(scan.check);
  return report;
}

}  // namespace hl::coordinator
