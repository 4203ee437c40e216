#include "store/publish.h"

#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"
#include "store/internal/batch_writer.h"

namespace hl::store {

absl::StatusOr<PublishReport> PublishLearnedPriors(PriorStore& store,
                                                   const priors::LearnedPriors& learned,
                                                   const scene::ModelCatalog& catalog,
                                                   const PublishOptions& options) {
  HL_ASSIGN_OR_RETURN(const uint64_t version, store.AllocateVersion());
  internal::BatchWriter writer(store, version, options.batch_entries, options.max_batch_poses);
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
  HL_RETURN_IF_ERROR(store.DropVersionsBelow(version));
  return report;
}

std::string DescribeLearnOptions(const priors::LearnOptions& o) {
  return absl::StrCat("max_pair_distance_m=", o.max_pair_distance_m, " min_support=", o.min_support,
                      " w_theta=", o.w_theta, " rho_min=", o.rho_min, " delta_min=", o.delta_min,
                      " chain_gap_m=", o.chain_gap_m, " max_wall_samples=", o.max_wall_samples,
                      " seed=", o.seed);
}

}  // namespace hl::store
