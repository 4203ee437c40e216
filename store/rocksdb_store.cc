#include "store/rocksdb_store.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "rocksdb/cache.h"
#include "rocksdb/db.h"
#include "rocksdb/filter_policy.h"
#include "rocksdb/options.h"
#include "rocksdb/slice_transform.h"
#include "rocksdb/table.h"
#include "rocksdb/write_batch.h"
#include "store/internal/batch.h"
#include "store/internal/keys.h"
#include "store/record_convert.h"

namespace hl::store {
namespace {

enum Family : int { kModels = 0, kPairwise, kChains, kHyper, kWall, kMeta, kFamilyCount };

constexpr char kCurrentVersionKey[] = "current_version";
constexpr char kAllocatedVersionKey[] = "allocated_version";
constexpr char kMetaSuffix[] = "meta";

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

// Decodes a value, checks it and that its ids match its key (a value stored under the wrong key is
// as corrupt as a bad checksum).
template <typename Record, typename T, typename KeyFn>
absl::StatusOr<T> DecodeChecked(absl::string_view bytes, absl::string_view key, KeyFn key_of) {
  Record record;
  HL_RETURN_IF_ERROR(internal::DecodeValue(bytes, key, &record));
  auto value = FromRecord(record);
  if (!value.ok()) {
    return absl::DataLossError(absl::StrCat("prior store value ", internal::DescribeKey(key), ": ",
                                            value.status().message()));
  }
  if (key_of(*value) != key) {
    return absl::DataLossError(absl::StrCat("prior store value ", internal::DescribeKey(key),
                                            ": its ids do not match its key"));
  }
  return std::move(value).value();
}

class RocksDbStore final : public PriorStore {
 public:
  RocksDbStore(std::string path, bool read_only, std::unique_ptr<rocksdb::DB> db,
               std::vector<rocksdb::ColumnFamilyHandle*> handles)
      : path_(std::move(path)),
        read_only_(read_only),
        db_(std::move(db)),
        handles_(std::move(handles)) {}

  ~RocksDbStore() override {
    for (auto* h : handles_) db_->DestroyColumnFamilyHandle(h).PermitUncheckedError();
    db_->Close().PermitUncheckedError();
  }

  absl::Status LoadVersion() {
    std::string value;
    rocksdb::Status s =
        db_->Get(rocksdb::ReadOptions(), handles_[kMeta], kCurrentVersionKey, &value);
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

  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const override {
    return Get<pb::ModelRecord, scene::Model>(kModels, internal::ModelKey(version(), model_id),
                                              ModelKeyOf());
  }

  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override {
    const std::string prefix = internal::DominantPrefix(version(), dominant);
    auto out = std::make_shared<std::vector<std::string>>();
    std::unique_ptr<rocksdb::Iterator> it(db_->NewIterator(WalkOptions(true), handles_[kPairwise]));
    for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
      out->emplace_back(it->key().data() + prefix.size(), it->key().size() - prefix.size());
    }
    HL_RETURN_IF_ERROR(FromRocks(it->status(), absl::StrCat("prior store '", path_, "' values ",
                                                            internal::DescribeKey(prefix))));
    return std::shared_ptr<const std::vector<std::string>>(std::move(out));
  }

  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override {
    return Get<pb::PairwiseRecord, priors::PairwisePriors>(
        kPairwise, internal::PairKey(version(), dominant, secondary),
        PairKeyOf<priors::PairwisePriors>());
  }

  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override {
    return Get<pb::ChainsRecord, priors::PatternChains>(
        kChains, internal::PairKey(version(), dominant, secondary),
        PairKeyOf<priors::PatternChains>());
  }

  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override {
    const auto canonical = priors::HyperKey::Make(key.dominant, key.secondaries);
    return Get<pb::HyperRecord, priors::HyperRelation>(
        kHyper, internal::HyperStoreKey(version(), canonical), HyperKeyOf());
  }

  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const override {
    return Get<pb::WallRecord, priors::WallPriors>(kWall, internal::ModelKey(version(), dominant),
                                                   WallKeyOf());
  }

  absl::StatusOr<StoreMeta> GetMeta() const override {
    const uint64_t v = version();
    const std::string key = absl::StrCat(internal::VersionPrefix(v), kMetaSuffix);
    rocksdb::PinnableSlice value;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), handles_[kMeta], key, &value);
    if (s.IsNotFound()) return StoreMeta{v, "", ""};
    HL_RETURN_IF_ERROR(FromRocks(s, path_));
    pb::MetaRecord record;
    HL_RETURN_IF_ERROR(
        internal::DecodeValue(absl::string_view(value.data(), value.size()), key, &record));
    return FromRecord(record);
  }

  absl::Status PutMeta(const StoreMeta& meta) override {
    HL_RETURN_IF_ERROR(CheckWritable());
    if (meta.version == 0) return absl::InvalidArgumentError("meta: version must be non-zero");
    rocksdb::WriteBatch batch;
    const std::string key = absl::StrCat(internal::VersionPrefix(meta.version), kMetaSuffix);
    HL_RETURN_IF_ERROR(
        FromRocks(batch.Put(handles_[kMeta], key, internal::EncodeValue(ToRecord(meta))), path_));
    HL_RETURN_IF_ERROR(FromRocks(
        batch.Put(handles_[kMeta], kCurrentVersionKey, internal::VersionPrefix(meta.version)),
        path_));
    HL_RETURN_IF_ERROR(FromRocks(db_->Write(SyncedWrite(), &batch), path_));
    // A published version is read far more than written: move it from the memtables and WAL into
    // table files, so later opens (read-only ones included) need not replay the log.
    HL_RETURN_IF_ERROR(FromRocks(db_->Flush(rocksdb::FlushOptions(), handles_), path_));
    version_.store(meta.version, std::memory_order_release);
    return absl::OkStatus();
  }

  absl::StatusOr<uint64_t> AllocateVersion() override {
    HL_RETURN_IF_ERROR(CheckWritable());
    hl::base::MutexLock lock(&allocate_mu_);
    std::string value;
    rocksdb::Status s =
        db_->Get(rocksdb::ReadOptions(), handles_[kMeta], kAllocatedVersionKey, &value);
    uint64_t allocated = 0;
    if (!s.IsNotFound()) {
      HL_RETURN_IF_ERROR(FromRocks(s, path_));
      allocated = VersionOfKey(value);
    }
    const uint64_t next = std::max(allocated, version()) + 1;
    HL_RETURN_IF_ERROR(FromRocks(db_->Put(SyncedWrite(), handles_[kMeta], kAllocatedVersionKey,
                                          internal::VersionPrefix(next)),
                                 path_));
    return next;
  }

  absl::Status DropVersionsBelow(uint64_t v) override {
    HL_RETURN_IF_ERROR(CheckWritable());
    if (version() < v) {
      return absl::FailedPreconditionError(
          absl::StrCat(path_, ": DropVersionsBelow: would drop the current version"));
    }
    // Every versioned key starts with its 8-byte big-endian version, so [0, v) is one key range
    // per family. The meta family's unversioned keys ("current_version", ...) start with a letter
    // and lie above any version prefix in use.
    const std::string begin = internal::VersionPrefix(0);
    const std::string end = internal::VersionPrefix(v);
    for (auto* handle : handles_) {
      HL_RETURN_IF_ERROR(
          FromRocks(db_->DeleteRange(rocksdb::WriteOptions(), handle, begin, end), path_));
    }
    return absl::OkStatus();
  }

  absl::Status Write(const WriteBatch& batch) override {
    HL_RETURN_IF_ERROR(CheckWritable());
    HL_RETURN_IF_ERROR(internal::ValidateBatch(batch));
    const uint64_t v = batch.version != 0 ? batch.version : version();
    rocksdb::WriteBatch wb;
    auto put = [&](Family f, const std::string& key, const google::protobuf::MessageLite& record) {
      return FromRocks(wb.Put(handles_[f], key, internal::EncodeValue(record)), path_);
    };
    for (const auto& m : batch.models) {
      HL_RETURN_IF_ERROR(put(kModels, internal::ModelKey(v, m.id), ToRecord(m)));
    }
    for (const auto& p : batch.pairwise) {
      HL_RETURN_IF_ERROR(
          put(kPairwise, internal::PairKey(v, p.dominant, p.secondary), ToRecord(p)));
    }
    for (const auto& c : batch.chains) {
      HL_RETURN_IF_ERROR(put(kChains, internal::PairKey(v, c.dominant, c.secondary), ToRecord(c)));
    }
    for (const auto& h : batch.hyper) {
      HL_ASSIGN_OR_RETURN(auto canonical, CanonicalHyperRelation(h));
      canonical.prior_version = v;
      HL_RETURN_IF_ERROR(
          put(kHyper, internal::HyperStoreKey(v, canonical.key), ToRecord(canonical)));
    }
    for (const auto& w : batch.walls) {
      HL_RETURN_IF_ERROR(put(kWall, internal::ModelKey(v, w.model), ToRecord(w)));
    }
    return FromRocks(db_->Write(rocksdb::WriteOptions(), &wb), path_);
  }

  absl::Status VisitModels(const Visitor<scene::Model>& visit) const override {
    return Walk<pb::ModelRecord, scene::Model>(kModels, internal::VersionPrefix(version()), false,
                                               ModelKeyOf(), visit);
  }
  absl::Status VisitPairwise(absl::string_view dominant,
                             const Visitor<priors::PairwisePriors>& visit) const override {
    return Walk<pb::PairwiseRecord, priors::PairwisePriors>(
        kPairwise, Prefix(dominant), !dominant.empty(), PairKeyOf<priors::PairwisePriors>(), visit);
  }
  absl::Status VisitChains(absl::string_view dominant,
                           const Visitor<priors::PatternChains>& visit) const override {
    return Walk<pb::ChainsRecord, priors::PatternChains>(
        kChains, Prefix(dominant), !dominant.empty(), PairKeyOf<priors::PatternChains>(), visit);
  }
  absl::Status VisitHyper(absl::string_view dominant,
                          const Visitor<priors::HyperRelation>& visit) const override {
    return Walk<pb::HyperRecord, priors::HyperRelation>(kHyper, Prefix(dominant), !dominant.empty(),
                                                        HyperKeyOf(), visit);
  }
  absl::Status VisitWalls(absl::string_view dominant,
                          const Visitor<priors::WallPriors>& visit) const override {
    if (dominant.empty()) {
      return Walk<pb::WallRecord, priors::WallPriors>(kWall, internal::VersionPrefix(version()),
                                                      false, WallKeyOf(), visit);
    }
    HL_ASSIGN_OR_RETURN(auto wall, GetWall(dominant));
    return wall ? visit(*wall) : absl::OkStatus();
  }

 private:
  // Key recomputation from a decoded value, at the version being read.
  struct ModelKeyOf {
    uint64_t v = 0;
    std::string operator()(const scene::Model& m) const { return internal::ModelKey(v, m.id); }
  };
  template <typename T>
  struct PairKeyOf {
    uint64_t v = 0;
    std::string operator()(const T& p) const {
      return internal::PairKey(v, p.dominant, p.secondary);
    }
  };
  struct HyperKeyOf {
    uint64_t v = 0;
    std::string operator()(const priors::HyperRelation& h) const {
      return internal::HyperStoreKey(v, h.key);
    }
  };
  struct WallKeyOf {
    uint64_t v = 0;
    std::string operator()(const priors::WallPriors& w) const {
      return internal::ModelKey(v, w.model);
    }
  };

  static rocksdb::WriteOptions SyncedWrite() {
    rocksdb::WriteOptions wo;
    wo.sync = true;
    return wo;
  }

  absl::Status CheckWritable() const {
    if (read_only_) {
      return absl::FailedPreconditionError(absl::StrCat(path_, ": store opened read-only"));
    }
    return absl::OkStatus();
  }

  std::string Prefix(absl::string_view dominant) const {
    return dominant.empty() ? internal::VersionPrefix(version())
                            : internal::DominantPrefix(version(), dominant);
  }

  template <typename Record, typename T, typename KeyFn>
  absl::StatusOr<std::shared_ptr<const T>> Get(Family family, const std::string& key,
                                               KeyFn key_of) const {
    rocksdb::PinnableSlice value;
    rocksdb::Status s = db_->Get(rocksdb::ReadOptions(), handles_[family], key, &value);
    if (s.IsNotFound()) return std::shared_ptr<const T>();
    HL_RETURN_IF_ERROR(
        FromRocks(s, absl::StrCat("prior store '", path_, "' value ", internal::DescribeKey(key))));
    key_of.v = VersionOfKey(key);
    HL_ASSIGN_OR_RETURN(
        T decoded,
        (DecodeChecked<Record, T>(absl::string_view(value.data(), value.size()), key, key_of)));
    return std::make_shared<const T>(std::move(decoded));
  }

  template <typename Record, typename T, typename KeyFn>
  absl::Status Walk(Family family, const std::string& prefix, bool by_dominant, KeyFn key_of,
                    const Visitor<T>& visit) const {
    key_of.v = VersionOfKey(prefix);
    std::unique_ptr<rocksdb::Iterator> it(
        db_->NewIterator(WalkOptions(by_dominant), handles_[family]));
    for (it->Seek(prefix); it->Valid() && it->key().starts_with(prefix); it->Next()) {
      const absl::string_view key(it->key().data(), it->key().size());
      HL_ASSIGN_OR_RETURN(
          T decoded, (DecodeChecked<Record, T>(
                         absl::string_view(it->value().data(), it->value().size()), key, key_of)));
      HL_RETURN_IF_ERROR(visit(decoded));
    }
    return FromRocks(it->status(), absl::StrCat("prior store '", path_, "' values ",
                                                internal::DescribeKey(prefix)));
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
  std::vector<rocksdb::ColumnFamilyHandle*> handles_;  // indexed by Family; owned, destroyed first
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

  std::vector<rocksdb::ColumnFamilyDescriptor> families;
  families.emplace_back(rocksdb::kDefaultColumnFamilyName, rocksdb::ColumnFamilyOptions());
  for (int f = 0; f < kFamilyCount; ++f) {
    rocksdb::ColumnFamilyOptions cf;
    cf.table_factory = table_factory;
    if (f == kPairwise || f == kChains || f == kHyper) {
      cf.prefix_extractor = prefix;
      cf.memtable_prefix_bloom_size_ratio = 0.05;
    }
    families.emplace_back(kColumnFamilies[f], cf);
  }

  rocksdb::DBOptions db_options;
  db_options.create_if_missing = options.create_if_missing;
  db_options.create_missing_column_families = options.create_if_missing;
  db_options.max_background_jobs = 2;

  rocksdb::DB* raw = nullptr;
  std::vector<rocksdb::ColumnFamilyHandle*> handles;
  rocksdb::Status s = options.read_only
                          ? rocksdb::DB::OpenForReadOnly(db_options, path, families, &handles, &raw)
                          : rocksdb::DB::Open(db_options, path, families, &handles, &raw);
  HL_RETURN_IF_ERROR(FromRocks(s, absl::StrCat("open prior store ", path)));
  std::unique_ptr<rocksdb::DB> db(raw);
  // handles[0] is the default family, which the store does not use.
  db->DestroyColumnFamilyHandle(handles[0]).PermitUncheckedError();
  handles.erase(handles.begin());
  auto store =
      std::make_unique<RocksDbStore>(path, options.read_only, std::move(db), std::move(handles));
  HL_RETURN_IF_ERROR(store->LoadVersion());
  return std::unique_ptr<PriorStore>(std::move(store));
}

}  // namespace hl::store
