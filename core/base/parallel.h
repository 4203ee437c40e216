// ParallelFor: tbb::parallel_for with its hand-offs made visible to ThreadSanitizer.
//
// Debian's oneTBB is built without ThreadSanitizer, so a TSan build cannot see that a loop body
// runs after what its caller did before the loop (and after oneTBB copied the body), nor that
// the caller's code after the loop runs after every body. The body handed to oneTBB announces
// both edges (core/base/mutex.h HappensBefore and HappensAfter, no-ops outside TSan builds): each
// copy of it releases, each run acquires before and releases after, and the caller acquires at
// the end. Nothing orders two bodies, so a race between bodies stays visible. Use these instead
// of tbb::parallel_for.
#pragma once

#include "core/base/mutex.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace hl::base {

namespace internal {

struct LoopEdges {
  char start = 0;  // the caller's code before the loop, and every copy of the body -> each body
  char end = 0;    // every body -> the caller's code after the loop
};

template <typename Range, typename Body>
class AnnouncedBody {
 public:
  AnnouncedBody(const Body* body, LoopEdges* edges) : body_(body), edges_(edges) {
    HappensBefore(&edges_->start);
  }
  AnnouncedBody(const AnnouncedBody& other) : body_(other.body_), edges_(other.edges_) {
    HappensBefore(&edges_->start);
  }
  AnnouncedBody& operator=(const AnnouncedBody&) = delete;

  void operator()(const Range& part) const {
    HappensAfter(&edges_->start);
    (*body_)(part);
    HappensBefore(&edges_->end);
  }

 private:
  const Body* body_;
  LoopEdges* edges_;
};

}  // namespace internal

// tbb::parallel_for(range, body): body(const Range&) for sub-ranges of `range`.
template <typename Range, typename Body>
void ParallelFor(const Range& range, const Body& body) {
  internal::LoopEdges edges;
  tbb::parallel_for(range, internal::AnnouncedBody<Range, Body>(&body, &edges));
  HappensAfter(&edges.end);
}

// tbb::parallel_for(first, last, body): body(i) for every i in [first, last).
template <typename Index, typename Body>
void ParallelFor(Index first, Index last, const Body& body) {
  ParallelFor(tbb::blocked_range<Index>(first, last), [&body](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i != r.end(); ++i) body(i);
  });
}

}  // namespace hl::base
