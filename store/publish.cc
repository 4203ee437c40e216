#include "store/publish.h"

#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"

namespace hl::store {
namespace {

// Accumulates entries and writes them in bounded batches.
class BatchWriter {
 public:
  BatchWriter(PriorStore& store, uint64_t version, const PublishOptions& options)
      : store_(store), options_(options) {
    batch_.version = version;
  }

  absl::Status Added(size_t poses) {
    poses_ += poses;
    if (batch_.size() >= options_.batch_entries || poses_ >= options_.max_batch_poses) return Flush();
    return absl::OkStatus();
  }

  absl::Status Flush() {
    if (batch_.size() == 0) return absl::OkStatus();
    HL_RETURN_IF_ERROR(store_.Write(batch_));
    ++batches_;
    batch_.Clear();
    poses_ = 0;
    return absl::OkStatus();
  }

  WriteBatch& batch() { return batch_; }
  size_t batches() const { return batches_; }

 private:
  PriorStore& store_;
  const PublishOptions& options_;
  WriteBatch batch_;
  size_t poses_ = 0;
  size_t batches_ = 0;
};

}  // namespace

absl::StatusOr<PublishReport> PublishLearnedPriors(PriorStore& store,
                                                   const priors::LearnedPriors& learned,
                                                   const scene::ModelCatalog& catalog,
                                                   const PublishOptions& options) {
  HL_ASSIGN_OR_RETURN(const uint64_t version, store.AllocateVersion());
  BatchWriter writer(store, version, options);
  PublishReport report;
  for (const auto& id : catalog.SortedIds()) {
    writer.batch().models.push_back(*catalog.Find(id));
    ++report.models;
    HL_RETURN_IF_ERROR(writer.Added(0));
  }
  for (const auto& p : learned.pairwise) {
    writer.batch().pairwise.push_back(p);
    ++report.pairwise;
    HL_RETURN_IF_ERROR(writer.Added(p.poses.size()));
  }
  for (const auto& c : learned.chains) {
    writer.batch().chains.push_back(c);
    ++report.chains;
    size_t indices = 0;
    for (const auto& chain : c.chains) indices += chain.size();
    HL_RETURN_IF_ERROR(writer.Added(indices / 4));
  }
  for (const auto& w : learned.wall) {
    writer.batch().walls.push_back(w);
    ++report.walls;
    HL_RETURN_IF_ERROR(writer.Added(w.samples.size() / 2));
  }
  HL_RETURN_IF_ERROR(writer.Flush());
  report.batches = writer.batches();
  report.meta = {version, options.learn_params, options.corpus_digest};
  HL_RETURN_IF_ERROR(store.PutMeta(report.meta));
  return report;
}

std::string DescribeLearnOptions(const priors::LearnOptions& o) {
  return absl::StrCat("max_pair_distance_m=", o.max_pair_distance_m, " min_support=", o.min_support,
                      " w_theta=", o.w_theta, " rho_min=", o.rho_min, " delta_min=", o.delta_min,
                      " chain_gap_m=", o.chain_gap_m, " max_wall_samples=", o.max_wall_samples,
                      " seed=", o.seed);
}

}  // namespace hl::store
