#include "core/priors/prior_types.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace hl::priors {

uint32_t PatternChains::Capacity() const {
  return static_cast<uint32_t>(capacity.Get([this] {
    size_t best = 0;
    for (const auto& chain : chains) best = std::max(best, chain.size());
    return static_cast<double>(best);
  }));
}

std::string HyperKey::Encode() const {
  return absl::StrCat(dominant, "|", absl::StrJoin(secondaries, ","));
}

HyperKey HyperKey::Make(std::string dominant, std::vector<std::string> secondaries) {
  std::sort(secondaries.begin(), secondaries.end());
  return HyperKey{std::move(dominant), std::move(secondaries)};
}

}  // namespace hl::priors
