// ParallelFor: tbb::parallel_for with its hand-offs made visible to ThreadSanitizer.
//
// Debian's oneTBB is built without ThreadSanitizer, so a TSan build cannot see that a loop body
// runs after what its caller did before the loop, nor that the caller's code after the loop runs
// after every body. These wrappers announce both edges (core/base/mutex.h HappensBefore and
// HappensAfter, no-ops outside TSan builds) on two addresses of their own, and nothing between
// two bodies: a race between bodies stays visible. Use them instead of tbb::parallel_for.
#pragma once

#include "core/base/mutex.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace hl::base {

namespace internal {
struct LoopEdges {
  char start = 0;  // the caller's code before the loop -> every body
  char end = 0;    // every body -> the caller's code after the loop
};
}  // namespace internal

// tbb::parallel_for(range, body): body(const Range&) for sub-ranges of `range`.
template <typename Range, typename Body>
void ParallelFor(const Range& range, const Body& body) {
  internal::LoopEdges edges;
  HappensBefore(&edges.start);
  tbb::parallel_for(range, [&](const Range& part) {
    HappensAfter(&edges.start);
    body(part);
    HappensBefore(&edges.end);
  });
  HappensAfter(&edges.end);
}

// tbb::parallel_for(first, last, body): body(i) for every i in [first, last).
template <typename Index, typename Body>
void ParallelFor(Index first, Index last, const Body& body) {
  internal::LoopEdges edges;
  HappensBefore(&edges.start);
  tbb::parallel_for(first, last, [&](Index i) {
    HappensAfter(&edges.start);
    body(i);
    HappensBefore(&edges.end);
  });
  HappensAfter(&edges.end);
}

}  // namespace hl::base
