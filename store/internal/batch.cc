#include "store/internal/batch.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"
#include "store/internal/keys.h"

namespace hl::store::internal {
namespace {

bool Finite(const scene::Transform& t) {
  return std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && std::isfinite(t.theta);
}

}  // namespace

absl::Status ValidateBatch(const WriteBatch& batch) {
  for (const auto& m : batch.models) {
    HL_RETURN_IF_ERROR(CheckId(m.id, "model"));
    const auto& b = m.bbox;
    for (double v : {b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z}) {
      if (!std::isfinite(v)) {
        return absl::InvalidArgumentError(absl::StrCat("model '", m.id, "': bbox: not finite"));
      }
    }
  }
  for (const auto& p : batch.pairwise) {
    HL_RETURN_IF_ERROR(CheckId(p.dominant, "pairwise dominant"));
    HL_RETURN_IF_ERROR(CheckId(p.secondary, absl::StrCat("pairwise '", p.dominant, "' secondary")));
    for (size_t i = 0; i < p.poses.size(); ++i) {
      if (!Finite(p.poses[i])) {
        return absl::InvalidArgumentError(absl::StrCat(
            "pairwise '", p.dominant, "' -> '", p.secondary, "': poses[", i, "]: not finite"));
      }
    }
  }
  for (const auto& c : batch.chains) {
    HL_RETURN_IF_ERROR(CheckId(c.dominant, "chains dominant"));
    HL_RETURN_IF_ERROR(CheckId(c.secondary, absl::StrCat("chains '", c.dominant, "' secondary")));
  }
  for (const auto& h : batch.hyper) {
    HL_RETURN_IF_ERROR(CheckId(h.key.dominant, "hyper dominant"));
    for (const auto& s : h.key.secondaries) {
      HL_RETURN_IF_ERROR(CheckId(s, absl::StrCat("hyper '", h.key.dominant, "' secondary")));
    }
    for (size_t i = 0; i < h.priors.size(); ++i) {
      if (h.priors[i].size() != h.key.secondaries.size()) {
        return absl::InvalidArgumentError(absl::StrCat("hyper '", h.key.Encode(), "': priors[", i,
                                                       "]: ", h.priors[i].size(), " indices for ",
                                                       h.key.secondaries.size(), " secondaries"));
      }
    }
  }
  for (const auto& w : batch.walls) {
    HL_RETURN_IF_ERROR(CheckId(w.model, "wall model"));
    for (size_t i = 0; i < w.samples.size(); ++i) {
      if (!std::isfinite(w.samples[i].distance) || !std::isfinite(w.samples[i].orientation)) {
        return absl::InvalidArgumentError(
            absl::StrCat("wall '", w.model, "': samples[", i, "]: not finite"));
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace hl::store::internal
