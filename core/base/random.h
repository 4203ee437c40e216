// Deterministic random numbers. Every random choice in hyperlayout draws from an Rng seeded by
// SeedFor(); the generator and the distributions below are defined here bit for bit, so a layout
// does not depend on the standard library's distribution implementations.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "absl/strings/string_view.h"

namespace hl::base {

// 64-bit FNV-1a of `s`, continued from `h`. Stable across platforms and runs.
uint64_t HashString(absl::string_view s, uint64_t h = 0xcbf29ce484222325ULL);
// Mixes two 64-bit values (splitmix64 finaliser). Stable across platforms and runs.
uint64_t HashCombine(uint64_t a, uint64_t b);

// seed = hash(job seed, room id, layout index): design 3.9.
uint64_t SeedFor(uint64_t job_seed, absl::string_view room_id, uint64_t layout_index);

// xoshiro256** seeded with splitmix64. Cheap to copy. Confined to one thread.
class Rng {
 public:
  explicit Rng(uint64_t seed);

  uint64_t Next();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n); n > 0. Lemire's unbiased method.
  uint64_t Below(uint64_t n);
  // Derives an independent generator for a named sub-task (e.g. one group).
  Rng Fork(uint64_t stream) const;

  template <typename T>
  void Shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Below(i)]);
  }

 private:
  uint64_t s_[4];
};

}  // namespace hl::base
