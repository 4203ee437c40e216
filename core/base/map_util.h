// Lookups in associative containers (std::map, absl::flat_hash_map, ...).
#pragma once

namespace hl::base {

// The value mapped to `key` in `map`, or null when there is none. The pointer is valid until the
// map is next changed.
template <typename Map, typename Key>
auto* FindOrNull(Map& map, const Key& key) {
  auto it = map.find(key);
  return it == map.end() ? nullptr : &it->second;
}

}  // namespace hl::base
