#include "core/priors/prior_kinds.h"

#include <algorithm>

namespace hl::priors {

std::string HyperEntry::EncodeKey(const Key& key) {
  if (!std::is_sorted(key.secondaries.begin(), key.secondaries.end())) {
    return EncodeKey(HyperKey::Make(key.dominant, key.secondaries));
  }
  std::string out = key.dominant;
  for (const auto& s : key.secondaries) {
    out.push_back('\0');
    out.append(s);
  }
  if (key.secondaries.empty()) out.push_back('\0');
  return out;
}

}  // namespace hl::priors
