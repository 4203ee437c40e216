#include "core/priors/pattern_chains.h"

#include <algorithm>
#include <bit>
#include <vector>

#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/priors/internal/prior_footprint.h"
#include "tbb/blocked_range.h"

namespace hl::priors {
namespace {

// Row-major K x K bit matrix: bit (i, j) set when priors i and j cannot both be in one chain.
class ConflictMatrix {
 public:
  explicit ConflictMatrix(size_t k) : words_((k + 63) / 64), bits_(k * words_, 0) {}

  size_t words() const { return words_; }
  const uint64_t* Row(size_t i) const { return bits_.data() + i * words_; }
  void Set(size_t i, size_t j) { bits_[i * words_ + j / 64] |= uint64_t{1} << (j % 64); }
  void CopyRow(const ConflictMatrix& from, size_t i) {
    std::copy(from.Row(i), from.Row(i) + words_, bits_.data() + i * words_);
  }
  bool Get(size_t i, size_t j) const { return (bits_[i * words_ + j / 64] >> (j % 64)) & 1; }

 private:
  size_t words_;
  std::vector<uint64_t> bits_;
};

// Index of the n-th (0-based) set bit of `bits`; the caller guarantees it exists.
uint32_t SelectBit(const std::vector<uint64_t>& bits, uint64_t n) {
  for (size_t w = 0; w < bits.size(); ++w) {
    const uint64_t count = static_cast<uint64_t>(std::popcount(bits[w]));
    if (n >= count) {
      n -= count;
      continue;
    }
    uint64_t word = bits[w];
    for (uint64_t skip = 0; skip < n; ++skip) word &= word - 1;
    return static_cast<uint32_t>(w * 64 + static_cast<size_t>(std::countr_zero(word)));
  }
  return 0;
}

}  // namespace

PatternChains BuildPatternChains(const PairwisePriors& priors, const scene::Model& secondary,
                                 const ChainOptions& options, uint64_t seed) {
  PatternChains out;
  out.dominant = priors.dominant;
  out.secondary = priors.secondary;
  const size_t k = priors.poses.size();
  if (k == 0) return out;

  std::vector<internal::PriorFootprint> footprints(k);
  for (size_t i = 0; i < k; ++i) footprints[i] = internal::FootprintAt(secondary, priors.poses[i]);

  // Upper triangle first (each row written by one task), then the full matrix, each row reading
  // its lower half from the finished upper one: exactly symmetric, each pair tested once.
  ConflictMatrix upper(k);
  hl::base::ParallelFor(
      tbb::blocked_range<size_t>(0, k, 32), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          for (size_t j = i + 1; j < k; ++j) {
            if (internal::Collide(footprints[i], footprints[j], options.chain_gap_m))
              upper.Set(i, j);
          }
        }
      });
  ConflictMatrix conflicts(k);
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, k, 64),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            conflicts.CopyRow(upper, i);
                            conflicts.Set(i, i);
                            for (size_t j = 0; j < i; ++j) {
                              if (upper.Get(j, i)) conflicts.Set(i, j);
                            }
                          }
                        });

  out.chains.resize(k);
  const size_t words = conflicts.words();
  hl::base::ParallelFor(
      tbb::blocked_range<size_t>(0, k, 16), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<uint64_t> remaining(words);
        for (size_t i = r.begin(); i != r.end(); ++i) {
          base::Rng rng(base::HashCombine(seed, i));
          std::vector<uint32_t>& chain = out.chains[i];
          chain.push_back(static_cast<uint32_t>(i));
          uint64_t count = 0;
          const uint64_t* row = conflicts.Row(i);
          for (size_t w = 0; w < words; ++w) {
            // Bits past k stay 0: the last word is masked.
            const uint64_t valid = (w + 1) * 64 <= k ? ~uint64_t{0} : (uint64_t{1} << (k % 64)) - 1;
            remaining[w] = ~row[w] & valid;
            count += static_cast<uint64_t>(std::popcount(remaining[w]));
          }
          while (count > 0) {
            const uint32_t next = SelectBit(remaining, rng.Below(count));
            chain.push_back(next);
            const uint64_t* next_row = conflicts.Row(next);
            count = 0;
            for (size_t w = 0; w < words; ++w) {
              remaining[w] &= ~next_row[w];
              count += static_cast<uint64_t>(std::popcount(remaining[w]));
            }
          }
        }
      });
  return out;
}

}  // namespace hl::priors
