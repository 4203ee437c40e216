#include "coordinator/journal_families.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"
#include "rocksdb/write_batch.h"
#include "store/rocksdb_logger.h"

namespace hl::coordinator {
namespace {

constexpr std::array<const char*, 3> kFamilyNames = {"default", "rooms", "events"};

// The key space in key order: each family's keys start with one byte.
struct Span {
  JournalFamily family;
  const char* begin;
  const char* end;  // "": to the last key
};
constexpr std::array<Span, 5> kSpans = {{{JournalFamily::kDefault, "", "e"},
                                         {JournalFamily::kEvents, "e", "f"},
                                         {JournalFamily::kDefault, "f", "r"},
                                         {JournalFamily::kRooms, "r", "s"},
                                         {JournalFamily::kDefault, "s", ""}}};

// Moves the rooms and events a journal without families holds in its default one to their
// families. Copied first, then deleted: a move cut by a crash is done again on the next open.
absl::Status MoveToFamilies(const JournalDb& journal, const std::string& dir) {
  rocksdb::DB* db = journal.db();
  rocksdb::ColumnFamilyHandle* from = journal.handle(JournalFamily::kDefault);
  const std::string what = absl::StrCat("journal: move the entries of '", dir, "' to families");
  for (const Span& span : kSpans) {
    if (span.family == JournalFamily::kDefault) continue;
    rocksdb::ReadOptions read;
    const rocksdb::Slice upper(span.end);
    read.iterate_upper_bound = &upper;
    std::unique_ptr<rocksdb::Iterator> it(db->NewIterator(read, from));
    it->Seek(span.begin);
    if (!it->Valid()) {
      if (!it->status().ok()) return JournalRocksStatus(it->status(), what);
      continue;
    }
    rocksdb::WriteBatch batch;
    for (; it->Valid(); it->Next()) {
      if (!batch.Put(journal.handle(span.family), it->key(), it->value()).ok()) {
        return absl::InternalError(what);
      }
      if (batch.GetDataSize() >= (size_t{4} << 20)) {
        if (absl::Status s = JournalRocksStatus(db->Write(rocksdb::WriteOptions(), &batch), what);
            !s.ok()) {
          return s;
        }
        batch.Clear();
      }
    }
    if (!it->status().ok()) return JournalRocksStatus(it->status(), what);
    if (!batch.DeleteRange(from, span.begin, span.end).ok()) return absl::InternalError(what);
    if (absl::Status s = JournalRocksStatus(db->Write(rocksdb::WriteOptions(), &batch), what);
        !s.ok()) {
      return s;
    }
    const rocksdb::Slice begin(span.begin), end(span.end);
    if (absl::Status s = JournalRocksStatus(
            db->CompactRange(rocksdb::CompactRangeOptions(), from, &begin, &end), what);
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status JournalRocksStatus(const rocksdb::Status& s, absl::string_view what) {
  if (s.ok()) return absl::OkStatus();
  if (s.IsNotFound()) return absl::NotFoundError(absl::StrCat(what, ": ", s.ToString()));
  if (s.IsCorruption()) return absl::DataLossError(absl::StrCat(what, ": ", s.ToString()));
  if (s.IsIOError()) return absl::UnavailableError(absl::StrCat(what, ": ", s.ToString()));
  return absl::InternalError(absl::StrCat(what, ": ", s.ToString()));
}

JournalFamily JournalFamilyOf(absl::string_view key) {
  if (key.empty()) return JournalFamily::kDefault;
  if (key[0] == 'r') return JournalFamily::kRooms;
  if (key[0] == 'e') return JournalFamily::kEvents;
  return JournalFamily::kDefault;
}

std::vector<JournalSegment> JournalSegments(absl::string_view begin, absl::string_view end) {
  std::vector<JournalSegment> out;
  for (const Span& span : kSpans) {
    const absl::string_view span_begin(span.begin), span_end(span.end);
    const absl::string_view lo = std::max(begin, span_begin);
    absl::string_view hi = span_end;
    if (hi.empty() || (!end.empty() && end < hi)) hi = end;
    if (!hi.empty() && lo >= hi) continue;
    out.push_back({span.family, std::string(lo), std::string(hi)});
  }
  return out;
}

JournalDb& JournalDb::operator=(JournalDb&& other) noexcept {
  if (this != &other) {
    (void)Close();
    db_ = std::move(other.db_);
    handles_ = std::exchange(other.handles_, {});
    owned_ = std::exchange(other.owned_, {});
  }
  return *this;
}

rocksdb::ColumnFamilyHandle* JournalDb::handle(JournalFamily family) const {
  return handles_[static_cast<size_t>(family)];
}

absl::Status JournalDb::FlushAll() {
  rocksdb::FlushOptions flush;
  flush.wait = true;
  for (rocksdb::ColumnFamilyHandle* h : owned_) {
    if (rocksdb::Status s = db_->Flush(flush, h); !s.ok())
      return JournalRocksStatus(s, "journal: flush");
  }
  return absl::OkStatus();
}

absl::Status JournalDb::Close() {
  if (!db_) return absl::OkStatus();
  for (rocksdb::ColumnFamilyHandle* h : owned_) (void)db_->DestroyColumnFamilyHandle(h);
  owned_.clear();
  handles_.clear();
  const rocksdb::Status closed = db_->Close();
  db_.reset();
  return JournalRocksStatus(closed, "journal: close");
}

absl::StatusOr<JournalDb> JournalDb::Open(const std::string& dir, const rocksdb::Options& options,
                                          bool read_only) {
  const std::string what = absl::StrCat("journal: open '", dir, "'");
  // RocksDB logs an error for a database folder that does not exist yet; a new journal is none.
  if (!read_only && options.create_if_missing) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
  }
  std::vector<std::string> existing;
  if (!rocksdb::DB::ListColumnFamilies(options, dir, &existing).ok()) existing.clear();  // new
  std::vector<rocksdb::ColumnFamilyDescriptor> descriptors;
  std::array<int, kFamilyNames.size()> index{};  // family -> descriptor, -1: absent
  for (size_t f = 0; f < kFamilyNames.size(); ++f) {
    const bool present =
        f == 0 || std::find(existing.begin(), existing.end(), kFamilyNames[f]) != existing.end();
    if (!present && read_only) {
      index[f] = -1;
      continue;
    }
    index[f] = static_cast<int>(descriptors.size());
    descriptors.emplace_back(kFamilyNames[f], rocksdb::ColumnFamilyOptions(options));
  }
  // A family this version does not know (none yet) is opened too: RocksDB opens all or none.
  for (const std::string& name : existing) {
    if (std::find_if(kFamilyNames.begin(), kFamilyNames.end(),
                     [&](const char* known) { return name == known; }) == kFamilyNames.end()) {
      descriptors.emplace_back(name, rocksdb::ColumnFamilyOptions(options));
    }
  }
  rocksdb::DBOptions db_options(options);
  db_options.create_missing_column_families = !read_only;
  if (db_options.info_log == nullptr) db_options.info_log = store::RocksDbLogger(what);
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::DB* raw = nullptr;
  const rocksdb::Status s =
      read_only ? rocksdb::DB::OpenForReadOnly(db_options, dir, descriptors, &handles, &raw)
                : rocksdb::DB::Open(db_options, dir, descriptors, &handles, &raw);
  if (!s.ok()) return JournalRocksStatus(s, what);
  JournalDb journal;
  journal.db_.reset(raw);
  journal.owned_ = handles;
  for (size_t f = 0; f < kFamilyNames.size(); ++f) {
    journal.handles_.push_back(handles[static_cast<size_t>(std::max(index[f], 0))]);
  }
  // Every open to write looks (a seek per family) whether a journal from before the families, or
  // a move cut short, left rooms or events in the default family.
  if (!read_only) {
    if (absl::Status moved = MoveToFamilies(journal, dir); !moved.ok()) return moved;
  }
  return journal;
}

}  // namespace hl::coordinator
