// The journal's RocksDB and its column families (coordinator/journal.h names the keys).
//
// Rooms (r/) and events (e/) each have a column family of their own; everything else (job
// records, attempts, damage marks, hyper-relation keys, the probe) is in the default one. A job's
// rooms and its events are each written in key order, so each family's memtable flushes into a
// table that overlaps no other and moves down the levels without being rewritten. In one family,
// every flushed table spanned from the running job's newest events to its newest rooms, so every
// compaction into level 1 rewrote all of that job's rooms below it: the compaction work grew
// with the job, and took half the coordinator's time in a 200,000-room job.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"

namespace hl::coordinator {

// A RocksDB status as the journal's: NotFound, DataLoss (corruption), Unavailable (I/O) or
// Internal, each prefixed with `what`.
absl::Status JournalRocksStatus(const rocksdb::Status& s, absl::string_view what);

enum class JournalFamily { kDefault = 0, kRooms = 1, kEvents = 2 };

// The family that holds `key`.
JournalFamily JournalFamilyOf(absl::string_view key);

// The key space cut where the family changes, in key order: [begin, end) holds keys of `family`
// only. `end` empty: to the last key.
struct JournalSegment {
  JournalFamily family;
  std::string begin, end;
};
// The segments that cover [begin, end) (`end` empty: to the last key), in key order, each cut to
// that range; empty ones are left out.
std::vector<JournalSegment> JournalSegments(absl::string_view begin, absl::string_view end);

// An open journal database with a handle per family. A journal written before the families
// existed has only the default one: opened read-only, every family's keys are read from it;
// opened to write, its rooms and events are first moved to their families.
class JournalDb {
 public:
  JournalDb() = default;
  JournalDb(JournalDb&& other) noexcept { *this = std::move(other); }
  JournalDb& operator=(JournalDb&& other) noexcept;
  ~JournalDb() { (void)Close(); }

  rocksdb::DB* db() const { return db_.get(); }
  rocksdb::ColumnFamilyHandle* handle(JournalFamily family) const;
  rocksdb::ColumnFamilyHandle* handle_of(absl::string_view key) const {
    return handle(JournalFamilyOf(key));
  }
  // Writes every family's memtable into a table and waits for it.
  absl::Status FlushAll();
  // Closes the database (a no-op when closed): the handles first, as RocksDB requires.
  absl::Status Close();

  // Opens `dir` with the column-family options of `family_options` (the same for every family)
  // and the database options of `options`. `read_only`: opens the families that exist; else
  // creates the missing ones and moves a journal's rooms and events out of the default family.
  static absl::StatusOr<JournalDb> Open(const std::string& dir, const rocksdb::Options& options,
                                        bool read_only);

 private:
  std::unique_ptr<rocksdb::DB> db_;
  std::vector<rocksdb::ColumnFamilyHandle*> handles_;  // by JournalFamily; may repeat the default
  std::vector<rocksdb::ColumnFamilyHandle*> owned_;    // what Close destroys
};

}  // namespace hl::coordinator
