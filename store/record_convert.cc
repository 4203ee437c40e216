#include "store/record_convert.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"

namespace hl::store {
namespace {

bool AllFinite(const google::protobuf::RepeatedField<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

absl::Status Bad(absl::string_view entry, absl::string_view field, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(entry, ": ", field, ": ", what));
}

}  // namespace

pb::ModelRecord ToRecord(const scene::Model& model) {
  pb::ModelRecord r;
  r.set_id(model.id);
  r.set_category(model.category);
  for (double v : {model.bbox.min.x, model.bbox.min.y, model.bbox.min.z, model.bbox.max.x,
                   model.bbox.max.y, model.bbox.max.z}) {
    r.add_bbox(v);
  }
  r.set_tier(static_cast<int32_t>(model.tier));
  r.set_dominant(model.dominant);
  return r;
}

absl::StatusOr<scene::Model> FromRecord(const pb::ModelRecord& r) {
  const std::string entry = absl::StrCat("model '", r.id(), "'");
  if (r.bbox_size() != 6)
    return Bad(entry, "bbox", absl::StrCat(r.bbox_size(), " numbers, want 6"));
  if (!AllFinite(r.bbox())) return Bad(entry, "bbox", "not finite");
  if (r.tier() < 0 || r.tier() > static_cast<int>(scene::Tier::kCeiling)) {
    return Bad(entry, "tier", absl::StrCat(r.tier(), " out of range"));
  }
  scene::Model m;
  m.id = r.id();
  m.category = r.category();
  m.bbox.min = {r.bbox(0), r.bbox(1), r.bbox(2)};
  m.bbox.max = {r.bbox(3), r.bbox(4), r.bbox(5)};
  m.tier = static_cast<scene::Tier>(r.tier());
  m.dominant = r.dominant();
  return m;
}

pb::PairwiseRecord ToRecord(const priors::PairwisePriors& p) {
  pb::PairwiseRecord r;
  r.set_dominant(p.dominant);
  r.set_secondary(p.secondary);
  r.mutable_poses()->Reserve(static_cast<int>(4 * p.poses.size()));
  for (const auto& pose : p.poses) {
    r.add_poses(pose.x);
    r.add_poses(pose.y);
    r.add_poses(pose.z);
    r.add_poses(pose.theta);
  }
  r.set_samples_removed(p.samples_removed);
  return r;
}

absl::StatusOr<priors::PairwisePriors> FromRecord(const pb::PairwiseRecord& r) {
  const std::string entry = absl::StrCat("pairwise '", r.dominant(), "' -> '", r.secondary(), "'");
  if (r.poses_size() % 4 != 0) {
    return Bad(entry, "poses", absl::StrCat(r.poses_size(), " numbers, not a multiple of 4"));
  }
  if (!AllFinite(r.poses())) return Bad(entry, "poses", "not finite");
  priors::PairwisePriors p;
  p.dominant = r.dominant();
  p.secondary = r.secondary();
  p.poses.resize(r.poses_size() / 4);
  for (size_t i = 0; i < p.poses.size(); ++i) {
    const int k = static_cast<int>(4 * i);
    p.poses[i] = {r.poses(k), r.poses(k + 1), r.poses(k + 2), r.poses(k + 3)};
  }
  p.samples_kept = static_cast<uint32_t>(p.poses.size());
  p.samples_removed = r.samples_removed();
  return p;
}

pb::ChainsRecord ToRecord(const priors::PatternChains& c) {
  pb::ChainsRecord r;
  r.set_dominant(c.dominant);
  r.set_secondary(c.secondary);
  for (const auto& chain : c.chains) {
    auto* out = r.add_chains();
    out->mutable_prior_indices()->Add(chain.begin(), chain.end());
  }
  return r;
}

absl::StatusOr<priors::PatternChains> FromRecord(const pb::ChainsRecord& r) {
  priors::PatternChains c;
  c.dominant = r.dominant();
  c.secondary = r.secondary();
  c.chains.reserve(r.chains_size());
  for (const auto& chain : r.chains()) {
    c.chains.emplace_back(chain.prior_indices().begin(), chain.prior_indices().end());
  }
  return c;
}

pb::HyperRecord ToRecord(const priors::HyperRelation& h) {
  pb::HyperRecord r;
  r.set_dominant(h.key.dominant);
  for (const auto& s : h.key.secondaries) r.add_secondaries(s);
  r.set_prior_version(h.prior_version);
  for (const auto& prior : h.priors) r.mutable_priors()->Add(prior.begin(), prior.end());
  return r;
}

absl::StatusOr<priors::HyperRelation> FromRecord(const pb::HyperRecord& r) {
  priors::HyperRelation h;
  h.key.dominant = r.dominant();
  h.key.secondaries.assign(r.secondaries().begin(), r.secondaries().end());
  h.prior_version = r.prior_version();
  const size_t n = h.key.secondaries.size();
  if (n == 0 ? r.priors_size() != 0 : r.priors_size() % n != 0) {
    return Bad(absl::StrCat("hyper '", h.key.Encode(), "'"), "priors",
               absl::StrCat(r.priors_size(), " indices for ", n, " secondaries"));
  }
  if (n > 0) {
    h.priors.reserve(r.priors_size() / n);
    for (int k = 0; k < r.priors_size(); k += static_cast<int>(n)) {
      h.priors.emplace_back(r.priors().begin() + k, r.priors().begin() + k + n);
    }
  }
  return h;
}

pb::WallRecord ToRecord(const priors::WallPriors& w) {
  pb::WallRecord r;
  r.set_model(w.model);
  r.mutable_samples()->Reserve(static_cast<int>(2 * w.samples.size()));
  for (const auto& s : w.samples) {
    r.add_samples(s.distance);
    r.add_samples(s.orientation);
  }
  return r;
}

absl::StatusOr<priors::WallPriors> FromRecord(const pb::WallRecord& r) {
  const std::string entry = absl::StrCat("wall '", r.model(), "'");
  if (r.samples_size() % 2 != 0) {
    return Bad(entry, "samples", absl::StrCat(r.samples_size(), " numbers, not a multiple of 2"));
  }
  if (!AllFinite(r.samples())) return Bad(entry, "samples", "not finite");
  priors::WallPriors w;
  w.model = r.model();
  w.samples.resize(r.samples_size() / 2);
  for (size_t i = 0; i < w.samples.size(); ++i) {
    w.samples[i] = {r.samples(static_cast<int>(2 * i)), r.samples(static_cast<int>(2 * i + 1))};
  }
  return w;
}

pb::MetaRecord ToRecord(const StoreMeta& meta) {
  pb::MetaRecord r;
  r.set_version(meta.version);
  r.set_learn_params(meta.learn_params);
  r.set_corpus_digest(meta.corpus_digest);
  return r;
}

absl::StatusOr<StoreMeta> FromRecord(const pb::MetaRecord& r) {
  return StoreMeta{r.version(), r.learn_params(), r.corpus_digest()};
}

priors::HyperKey FromMessage(const pb::HyperKeyMessage& message) {
  return priors::HyperKey::Make(message.dominant(),
                                {message.secondaries().begin(), message.secondaries().end()});
}

pb::HyperKeyMessage ToMessage(const priors::HyperKey& key) {
  pb::HyperKeyMessage m;
  m.set_dominant(key.dominant);
  for (const auto& s : key.secondaries) m.add_secondaries(s);
  return m;
}

}  // namespace hl::store
