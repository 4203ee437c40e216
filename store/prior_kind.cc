#include "store/prior_kind.h"

#include <algorithm>
#include <cmath>

#include "store/prior_store.h"
#include "store/record_convert.h"

namespace hl::store {
namespace {

bool Finite(const scene::Transform& t) {
  return std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && std::isfinite(t.theta);
}

}  // namespace

template <priors::EntryKind E, typename R>
R ConvertedRecord<E, R>::ToRecord(const typename E::Value& value) {
  return store::ToRecord(value);
}
template <priors::EntryKind E, typename R>
absl::StatusOr<typename E::Value> ConvertedRecord<E, R>::FromRecord(const R& record) {
  return store::FromRecord(record);
}
template struct ConvertedRecord<priors::ModelEntry, ::hyperlayout::v1::ModelRecord>;
template struct ConvertedRecord<priors::PairwiseEntry, ::hyperlayout::v1::PairwiseRecord>;
template struct ConvertedRecord<priors::ChainsEntry, ::hyperlayout::v1::ChainsRecord>;
template struct ConvertedRecord<priors::HyperEntry, ::hyperlayout::v1::HyperRecord>;
template struct ConvertedRecord<priors::WallEntry, ::hyperlayout::v1::WallRecord>;

absl::Status ModelKind::Validate(const Value& m) {
  HL_RETURN_IF_ERROR(internal::CheckId(m.id, "model"));
  const auto& b = m.bbox;
  for (double v : {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}) {
    if (!std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrCat("model '", m.id, "': bbox: not finite"));
    }
  }
  return absl::OkStatus();
}

absl::Status PairwiseKind::Validate(const Value& p) {
  HL_RETURN_IF_ERROR(internal::CheckId(p.dominant, "pairwise dominant"));
  HL_RETURN_IF_ERROR(
      internal::CheckId(p.secondary, absl::StrCat("pairwise '", p.dominant, "' secondary")));
  for (size_t i = 0; i < p.poses.size(); ++i) {
    if (!Finite(p.poses[i])) {
      return absl::InvalidArgumentError(absl::StrCat("pairwise '", p.dominant, "' -> '",
                                                     p.secondary, "': poses[", i, "]: not finite"));
    }
  }
  return absl::OkStatus();
}

absl::Status ChainsKind::Validate(const Value& c) {
  HL_RETURN_IF_ERROR(internal::CheckId(c.dominant, "chains dominant"));
  return internal::CheckId(c.secondary, absl::StrCat("chains '", c.dominant, "' secondary"));
}

absl::Status HyperKind::Validate(const Value& h) {
  HL_RETURN_IF_ERROR(internal::CheckId(h.key.dominant, "hyper dominant"));
  for (const auto& s : h.key.secondaries) {
    HL_RETURN_IF_ERROR(
        internal::CheckId(s, absl::StrCat("hyper '", h.key.dominant, "' secondary")));
  }
  for (size_t i = 0; i < h.priors.size(); ++i) {
    if (h.priors[i].size() != h.key.secondaries.size()) {
      return absl::InvalidArgumentError(absl::StrCat("hyper '", h.key.Encode(), "': priors[", i,
                                                     "]: ", h.priors[i].size(), " indices for ",
                                                     h.key.secondaries.size(), " secondaries"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<HyperKind::Value> HyperKind::Canonical(const Value& h, uint64_t version) {
  HL_ASSIGN_OR_RETURN(Value canonical, CanonicalHyperRelation(h));
  canonical.prior_version = version;
  return canonical;
}

absl::Status WallKind::Validate(const Value& w) {
  HL_RETURN_IF_ERROR(internal::CheckId(w.model, "wall model"));
  for (size_t i = 0; i < w.samples.size(); ++i) {
    if (!std::isfinite(w.samples[i].distance) || !std::isfinite(w.samples[i].orientation)) {
      return absl::InvalidArgumentError(
          absl::StrCat("wall '", w.model, "': samples[", i, "]: not finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace hl::store
