#include "store/rocksdb_store.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/base/env.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "rocksdb/cache.h"
#include "rocksdb/db.h"
#include "rocksdb/filter_policy.h"
#include "rocksdb/options.h"
#include "rocksdb/slice_transform.h"
#include "rocksdb/table.h"
#include "rocksdb/write_batch.h"
#include "store/internal/keys.h"
#include "store/prior_kind.h"
#include "store/record_convert.h"
#include "store/rocksdb_logger.h"

namespace hl::store {
namespace {

constexpr char kMetaFamily[] = "meta";
constexpr char kCurrentVersionKey[] = "current_version";
constexpr char kAllocatedVersionKey[] = "allocated_version";
constexpr char kMetaSuffix[] = "meta";

// The free space kept beside what a write and a flush of the memtables take (see CheckWrite).
constexpr uint64_t kSpaceReserveBytes = uint64_t{16} << 20;

absl::Status FromRocks(const rocksdb::Status& s, absl::string_view context) {
  if (s.ok()) return absl::OkStatus();
  const std::string message = absl::StrCat(context, ": ", s.ToString());
  switch (s.code()) {
    case rocksdb::Status::kNotFound:
      return absl::NotFoundError(message);
    case rocksdb::Status::kCorruption:  // a checksum mismatch: the bytes on disk are damaged
      return absl::DataLossError(
          absl::StrCat(context, ": damaged on disk (DATA_LOSS): ", s.ToString()));
    case rocksdb::Status::kNotSupported:
      return absl::UnimplementedError(message);
    case rocksdb::Status::kInvalidArgument:
      return absl::InvalidArgumentError(message);
    case rocksdb::Status::kIOError:
    case rocksdb::Status::kBusy:
    case rocksdb::Status::kTryAgain:
    case rocksdb::Status::kIncomplete:
      return absl::UnavailableError(message);
    case rocksdb::Status::kTimedOut:
      return absl::DeadlineExceededError(message);
    case rocksdb::Status::kAborted:
      return absl::AbortedError(message);
    case rocksdb::Status::kShutdownInProgress:
      return absl::CancelledError(message);
    default:
      return absl::InternalError(message);
  }
}

// Prefix of pair and hyper keys: version + dominant + '\0'. Lets the bloom filters and
// prefix_same_as_start iterators serve GetSecondaries without touching other dominants.
class DominantPrefixTransform final : public rocksdb::SliceTransform {
 public:
  const char* Name() const override { return "hl.DominantPrefix"; }
  rocksdb::Slice Transform(const rocksdb::Slice& key) const override {
    const absl::string_view k(key.data(), key.size());
    const size_t nul = k.find('\0', 8);
    return rocksdb::Slice(key.data(), nul + 1);
  }
  bool InDomain(const rocksdb::Slice& key) const override {
    const absl::string_view k(key.data(), key.size());
    return k.size() > 8 && k.find('\0', 8) != absl::string_view::npos;
  }
};

// Version-wide walks use keys outside the prefix domain, so they seek in total order.
rocksdb::ReadOptions WalkOptions(bool by_dominant) {
  rocksdb::ReadOptions ro;
  if (by_dominant) {
    ro.prefix_same_as_start = true;
  } else {
    ro.total_order_seek = true;
  }
  return ro;
}

class RocksDbStore final : public PriorStore {
 public:
  using Families = absl::flat_hash_map<std::string, rocksdb::ColumnFamilyHandle*>;

  RocksDbStore(std::string path, bool read_only, std::unique_ptr<rocksdb::DB> db, Families families,
               rocksdb::ColumnFamilyOptions new_family_options)
      : path_(std::move(path)),
        read_only_(read_only),
        db_(std::move(db)),
        families_(std::move(families)),
        new_family_options_(std::move(new_family_options)),
        meta_(families_.at(kMetaFamily)) {}

  ~RocksDbStore() override {
    for (auto& [name, h] : families_) db_->DestroyColumnFamilyHandle(h).PermitUncheckedError();
    for (auto& [name, h] : created_) db_->DestroyColumnFamilyHandle(h).PermitUncheckedError();
    db_->Close().PermitUncheckedError();
  }

  absl::Status LoadVersion() {
    std::string value;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), meta_, kCurrentVersionKey, &value);
    if (s.IsNotFound()) return absl::OkStatus();
    HL_RETURN_IF_ERROR(FromRocks(s, path_));
    if (value.size() != 8) {
      return absl::DataLossError(
          absl::StrCat(path_, ": meta current_version: ", value.size(), " bytes, want 8"));
    }
    uint64_t v = 0;
    for (char c : value) v = (v << 8) | static_cast<unsigned char>(c);
    version_.store(v, std::memory_order_release);
    return absl::OkStatus();
  }

  uint64_t version() const override { return version_.load(std::memory_order_acquire); }

  absl::StatusOr<StoreMeta> GetMeta() const override {
    const uint64_t v = version();
    const std::string key = absl::StrCat(internal::VersionPrefix(v), kMetaSuffix);
    rocksdb::PinnableSlice value;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), meta_, key, &value);
    if (s.IsNotFound()) return StoreMeta{v, "", ""};
    HL_RETURN_IF_ERROR(FromRocks(s, path_));
    pb::MetaRecord record;
    HL_RETURN_IF_ERROR(
        internal::DecodeValue(absl::string_view(value.data(), value.size()), key, &record));
    return FromRecord(record);
  }

  absl::Status PutMeta(const StoreMeta& meta) override {
    HL_RETURN_IF_ERROR(CheckWrite(0));
    if (meta.version == 0) return absl::InvalidArgumentError("meta: version must be non-zero");
    rocksdb::WriteBatch batch;
    const std::string key = absl::StrCat(internal::VersionPrefix(meta.version), kMetaSuffix);
    HL_RETURN_IF_ERROR(
        FromRocks(batch.Put(meta_, key, internal::EncodeValue(ToRecord(meta))), path_));
    HL_RETURN_IF_ERROR(FromRocks(
        batch.Put(meta_, kCurrentVersionKey, internal::VersionPrefix(meta.version)), path_));
    HL_RETURN_IF_ERROR(FromRocks(db_->Write(SyncedWrite(), &batch), path_));
    // A published version is read far more than written: move it from the memtables and WAL into
    // table files, so later opens (read-only ones included) need not replay the log.
    HL_RETURN_IF_ERROR(FromRocks(db_->Flush(rocksdb::FlushOptions(), AllFamilies()), path_));
    version_.store(meta.version, std::memory_order_release);
    return absl::OkStatus();
  }

  absl::StatusOr<uint64_t> AllocateVersion() override {
    HL_RETURN_IF_ERROR(CheckWrite(0));
    hl::base::MutexLock lock(&allocate_mu_);
    std::string value;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), meta_, kAllocatedVersionKey, &value);
    uint64_t allocated = 0;
    if (!s.IsNotFound()) {
      HL_RETURN_IF_ERROR(FromRocks(s, path_));
      allocated = VersionOfKey(value);
    }
    const uint64_t next = std::max(allocated, version()) + 1;
    HL_RETURN_IF_ERROR(FromRocks(
        db_->Put(SyncedWrite(), meta_, kAllocatedVersionKey, internal::VersionPrefix(next)),
        path_));
    return next;
  }

  absl::Status DropVersionsBelow(uint64_t v) override {
    HL_RETURN_IF_ERROR(CheckWrite(0));
    if (version() < v) {
      return absl::FailedPreconditionError(
          absl::StrCat(path_, ": DropVersionsBelow: would drop the current version"));
    }
    // Every versioned key starts with its 8-byte big-endian version, so [0, v) is one key range
    // per family. The meta family's unversioned keys ("current_version", ...) start with a letter
    // and lie above any version prefix in use.
    const std::string begin = internal::VersionPrefix(0);
    const std::string end = internal::VersionPrefix(v);
    for (auto* handle : AllFamilies()) {
      HL_RETURN_IF_ERROR(
          FromRocks(db_->DeleteRange(rocksdb::WriteOptions(), handle, begin, end), path_));
    }
    return absl::OkStatus();
  }

  absl::StatusOr<bool> ReadRaw(absl::string_view table, const std::string& key,
                               std::string* value) const override {
    rocksdb::ColumnFamilyHandle* family = Family(table);
    if (family == nullptr) return false;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), family, key, value);
    if (s.IsNotFound()) return false;
    HL_RETURN_IF_ERROR(
        FromRocks(s, absl::StrCat("prior store '", path_, "' value ", internal::DescribeKey(key))));
    return true;
  }

  absl::Status ScanRaw(absl::string_view table, const std::string& prefix, bool by_dominant,
                       const RawVisitor& visit) const override {
    rocksdb::ColumnFamilyHandle* family = Family(table);
    if (family == nullptr) return absl::OkStatus();
    std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(WalkOptions(by_dominant), family));
    for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
      HL_RETURN_IF_ERROR(visit(absl::string_view(it->key().data(), it->key().size()),
                               absl::string_view(it->value().data(), it->value().size())));
    }
    return FromRocks(it->status(), absl::StrCat("prior store '", path_, "' values ",
                                                internal::DescribeKey(prefix)));
  }

 protected:
  absl::Status WriteRaw(absl::Span<const RawEntry> entries) override {
    size_t bytes = 0;
    for (const auto& e : entries) bytes += e.key.size() + e.value.size();
    HL_RETURN_IF_ERROR(CheckWrite(bytes));
    rocksdb::WriteBatch wb;
    for (const auto& e : entries) {
      HL_ASSIGN_OR_RETURN(rocksdb::ColumnFamilyHandle * family, FamilyForWrite(e.table));
      HL_RETURN_IF_ERROR(FromRocks(wb.Put(family, e.key, e.value), path_));
    }
    return FromRocks(db_->Write(rocksdb::WriteOptions(), &wb), path_);
  }

  absl::Status CheckWritable() const override {
    if (read_only_) {
      return absl::FailedPreconditionError(absl::StrCat(path_, ": store opened read-only"));
    }
    return absl::OkStatus();
  }

 private:
  // RocksDB must never see a full disk: a write-ahead-log append that fails leaves its writer in a
  // state where the next write aborts the process (an assertion in Debian's RocksDB 7.8), and a
  // flush that fails stops every write until RocksDB finds 64 MB free. So a write goes ahead only
  // while the disk has room for it, for flushing every memtable, and a reserve; otherwise it is
  // UNAVAILABLE, as for a store that cannot be reached: a waiting hyper-relation is generated
  // again once there is room, and `learn` fails naming the store. A write of `bytes` first checks
  // here, after CheckWritable.
  absl::Status CheckWrite(size_t bytes) const {
    HL_RETURN_IF_ERROR(CheckWritable());
    const std::optional<uint64_t> free = base::FreeBytes(path_);
    if (!free.has_value()) return absl::OkStatus();  // unknown: let RocksDB try
    uint64_t memtables = 0;
    if (!db_->GetAggregatedIntProperty(rocksdb::DB::Properties::kCurSizeAllMemTables, &memtables))
      memtables = 0;
    const uint64_t needed = kSpaceReserveBytes + memtables + bytes;
    if (*free >= needed) return absl::OkStatus();
    return absl::UnavailableError(absl::StrCat("prior store '", path_, "': ", *free,
                                               " bytes free, fewer than the ", needed,
                                               " a write needs with the reserve (disk full?)"));
  }

  // The family of `table`; nullptr when it was never created (it holds nothing).
  rocksdb::ColumnFamilyHandle* Family(absl::string_view table) const {
    if (auto it = families_.find(table); it != families_.end()) return it->second;
    hl::base::ReaderMutexLock lock(&created_mu_);
    auto it = created_.find(table);
    return it == created_.end() ? nullptr : it->second;
  }

  // The family of `table`, created on first use: a kind no store on disk had yet.
  absl::StatusOr<rocksdb::ColumnFamilyHandle*> FamilyForWrite(absl::string_view table) {
    if (rocksdb::ColumnFamilyHandle* family = Family(table)) return family;
    hl::base::MutexLock lock(&created_mu_);
    if (auto it = created_.find(table); it != created_.end()) return it->second;
    rocksdb::ColumnFamilyHandle* family = nullptr;
    HL_RETURN_IF_ERROR(
        FromRocks(db_->CreateColumnFamily(new_family_options_, std::string(table), &family),
                  absl::StrCat("prior store '", path_, "': create column family ", table)));
    created_.emplace(std::string(table), family);
    return family;
  }

  std::vector<rocksdb::ColumnFamilyHandle*> AllFamilies() const {
    std::vector<rocksdb::ColumnFamilyHandle*> out;
    for (const auto& [name, h] : families_) out.push_back(h);
    hl::base::ReaderMutexLock lock(&created_mu_);
    for (const auto& [name, h] : created_) out.push_back(h);
    return out;
  }

  static rocksdb::WriteOptions SyncedWrite() {
    rocksdb::WriteOptions wo;
    wo.sync = true;
    return wo;
  }

  static uint64_t VersionOfKey(absl::string_view key) {
    uint64_t v = 0;
    for (int i = 0; i < 8 && i < static_cast<int>(key.size()); ++i) {
      v = (v << 8) | static_cast<unsigned char>(key[i]);
    }
    return v;
  }

  const std::string path_;
  const bool read_only_;
  std::atomic<uint64_t> version_{0};
  hl::base::Mutex allocate_mu_;  // serialises AllocateVersion's read-modify-write
  std::unique_ptr<rocksdb::DB> db_;
  // The families open since Open (the built-in kinds' and any others on disk), immutable; and
  // those created since. Handles owned, destroyed before db_ closes.
  const Families families_;
  const rocksdb::ColumnFamilyOptions new_family_options_;
  rocksdb::ColumnFamilyHandle* const meta_;
  mutable hl::base::Mutex created_mu_;
  Families created_ ABSL_GUARDED_BY(created_mu_);
};

}  // namespace

absl::StatusOr<std::unique_ptr<PriorStore>> OpenRocksDbStore(const std::string& path,
                                                             const RocksDbStoreOptions& options) {
  // RocksDB creates the folder (for its LOG) even when it may not create the database: a
  // mistyped path must not leave an empty store behind.
  if (options.read_only || !options.create_if_missing) {
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::path(path) / "CURRENT", ec)) {
      return absl::NotFoundError(absl::StrCat(
          "prior store '", path, "': no store there (create one with `hyperlayout learn` or ",
          "`hyperlayout priors import`)"));
    }
  }
  // RocksDB logs an error for a database folder that does not exist yet; a new store is no error.
  if (!options.read_only && options.create_if_missing) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
  }
  rocksdb::BlockBasedTableOptions table;
  table.block_cache = rocksdb::NewLRUCache(options.block_cache_bytes);
  table.filter_policy.reset(rocksdb::NewBloomFilterPolicy(options.bloom_bits_per_key));
  table.whole_key_filtering = true;
  // Index and filter blocks stay out of the cache budget and are loaded when a table opens, so a
  // cold point lookup costs one data-block read.
  table.cache_index_and_filter_blocks = false;
  auto table_factory =
      std::shared_ptr<rocksdb::TableFactory>(rocksdb::NewBlockBasedTableFactory(table));
  std::shared_ptr<const rocksdb::SliceTransform> prefix =
      std::make_shared<DominantPrefixTransform>();

  rocksdb::ColumnFamilyOptions plain;
  plain.table_factory = table_factory;
  rocksdb::ColumnFamilyOptions by_dominant = plain;
  by_dominant.prefix_extractor = prefix;
  // A memtable filter of 1% of the write buffer (640 KB): the memtables hold what was written
  // since the last flush (generated hyper-relations, mostly), and the filter is allocated and
  // zeroed for every family at each open, which a `layout` run pays before its first room.
  by_dominant.memtable_prefix_bloom_size_ratio = 0.01;

  rocksdb::DBOptions db_options;
  db_options.create_if_missing = options.create_if_missing;
  db_options.create_missing_column_families = options.create_if_missing;
  db_options.max_background_jobs = 2;
  db_options.info_log = RocksDbLogger(absl::StrCat("prior store ", path));

  // Every family on disk must be opened (kinds this build does not know included), and the
  // built-in kinds' families exist from the first open on.
  std::vector<std::string> names;
  if (!rocksdb::DB::ListColumnFamilies(db_options, path, &names).ok()) names.clear();
  for (const KindInfo& kind : kBuiltInKinds) names.emplace_back(kind.name);
  names.emplace_back(kMetaFamily);
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  std::vector<rocksdb::ColumnFamilyDescriptor> families;
  for (const auto& name : names) {
    if (name == rocksdb::kDefaultColumnFamilyName) continue;
    const bool keyed_by_dominant =
        std::any_of(std::begin(kBuiltInKinds), std::end(kBuiltInKinds),
                    [&](const KindInfo& kind) { return kind.by_dominant && kind.name == name; });
    families.emplace_back(name, keyed_by_dominant ? by_dominant : plain);
  }
  families.emplace_back(rocksdb::kDefaultColumnFamilyName, rocksdb::ColumnFamilyOptions());

  rocksdb::DB* raw = nullptr;
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::Status s = options.read_only
                          ? rocksdb::DB::OpenForReadOnly(db_options, path, families, &handles, &raw)
                          : rocksdb::DB::Open(db_options, path, families, &handles, &raw);
  HL_RETURN_IF_ERROR(FromRocks(s, absl::StrCat("open prior store ", path)));
  std::unique_ptr<rocksdb::DB> db(raw);
  // The default family (last) is not used by the store.
  db->DestroyColumnFamilyHandle(handles.back()).PermitUncheckedError();
  handles.pop_back();
  RocksDbStore::Families open;
  for (auto* h : handles) open.emplace(h->GetName(), h);
  auto store = std::make_unique<RocksDbStore>(path, options.read_only, std::move(db),
                                              std::move(open), plain);
  HL_RETURN_IF_ERROR(store->LoadVersion());
  if (options.require_published) HL_RETURN_IF_ERROR(CheckPublished(*store, path));
  return std::unique_ptr<PriorStore>(std::move(store));
}

}  // namespace hl::store
