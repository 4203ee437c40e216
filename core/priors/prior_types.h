// The priors the paper learns (section 4), as value types shared by learning, the store and the
// layout engine. Immutable once built; shared as std::shared_ptr<const T>.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace hl::priors {

// One relative pose: the secondary's transform in the dominant's frame, position divided by the
// dominant's scale per axis (design 3.1).
using RelativePose = scene::Transform;

// A number derived from an entry's immutable content, computed once by the first reader that needs
// it (the layout engine's coherence of a pairwise prior, which every room would otherwise compute
// again). Copies and assignments start empty, so a copy whose content is changed afterwards never
// carries a stale value. Thread-safe: readers racing to compute it store the same value.
class DerivedValue {
 public:
  DerivedValue() = default;
  DerivedValue(const DerivedValue&) {}
  DerivedValue& operator=(const DerivedValue&) { return *this; }
  ~DerivedValue() = default;

  // The value, from `compute` (which returns >= 0) the first time.
  template <typename Compute>
  double Get(Compute&& compute) const {
    double v = value_.load(std::memory_order_relaxed);
    if (v < 0) {
      v = compute();
      value_.store(v, std::memory_order_relaxed);
    }
    return v;
  }

 private:
  mutable std::atomic<double> value_{-1};  // < 0: not computed yet
};

// P_ab: the denoised relative poses of secondary model b around dominant model a.
struct PairwisePriors {
  std::string dominant;   // model id
  std::string secondary;  // model id
  std::vector<RelativePose> poses;
  uint32_t samples_kept = 0;     // == poses.size()
  uint32_t samples_removed = 0;  // noise removed by DPC
  DerivedValue coherence;        // layout::PriorCoherence of the poses, once computed
};

// Pattern chains for copies of one secondary around one dominant (design 3.3). Each chain lists
// indices into PairwisePriors::poses whose footprints do not overlap.
struct PatternChains {
  std::string dominant;
  std::string secondary;
  std::vector<std::vector<uint32_t>> chains;
  // How many copies of the secondary the dominant can take: the longest chain (found once: a room
  // asks for it on every edge).
  uint32_t Capacity() const;
  DerivedValue capacity;  // Capacity(), once computed
};

// The key of a hyper-relation: a dominant and a sorted multiset of secondaries (design 3.4).
struct HyperKey {
  std::string dominant;
  std::vector<std::string> secondaries;  // sorted ascending, duplicates kept
  // Stable text form "dominant|sec1,sec2,..." used as store key and in logs.
  std::string Encode() const;
  static HyperKey Make(std::string dominant, std::vector<std::string> secondaries);  // sorts
  friend bool operator==(const HyperKey&, const HyperKey&) = default;
  template <typename H>
  friend H AbslHashValue(H h, const HyperKey& k) {
    return H::combine(std::move(h), k.dominant, k.secondaries);
  }
};

// A hyper-relation: a set of hyper-priors, each one prior index per member of key.secondaries (in
// the key's order) into that member's PairwisePriors::poses.
struct HyperRelation {
  HyperKey key;
  uint64_t prior_version = 0;
  std::vector<std::vector<uint32_t>> priors;
};

// Wall prior sample (design 3.5).
struct WallSample {
  double distance = 0;     // group back to nearest wall [m]
  double orientation = 0;  // relative to that wall's inward normal [rad]
};
struct WallPriors {
  std::string model;  // dominant model id
  std::vector<WallSample> samples;
};

}  // namespace hl::priors
