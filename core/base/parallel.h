// ParallelFor: tbb::parallel_for with its hand-offs made visible to ThreadSanitizer.
//
// Debian's oneTBB is built without ThreadSanitizer, so a TSan build cannot see that a loop body
// runs after what its caller did before the loop (and after oneTBB copied the body), nor that
// the caller's code after the loop runs after every body. The body handed to oneTBB announces
// these edges (core/base/mutex.h HappensBefore and HappensAfter, no-ops outside TSan builds) and
// no others, so a race between two runs of the body stays visible. Use these instead of
// tbb::parallel_for.
#pragma once

#include "core/base/mutex.h"
#include "tbb/blocked_range.h"
#include "tbb/parallel_for.h"

namespace hl::base {

namespace internal {

// What oneTBB runs: a pointer to the caller's body, announced per object. Each copy (made by the
// thread that splits the range) acquires its source and releases itself, and a run acquires its
// object, so a run sees what the caller did before the loop and what the splitting thread did
// before the split; a copy made where an earlier one was (oneTBB recycles task memory) comes
// after that one's last run. These are the hand-offs oneTBB makes inside its library.
template <typename Range, typename Body>
class AnnouncedBody {
 public:
  AnnouncedBody(const Body* body, char* end) : body_(body), end_(end) { HappensBefore(this); }
  AnnouncedBody(const AnnouncedBody& other) {
    HappensAfter(this);  // oneTBB recycles task memory: after the last use of this address
    HappensAfter(&other);
    body_ = other.body_;
    end_ = other.end_;
    HappensBefore(this);
  }
  AnnouncedBody& operator=(const AnnouncedBody&) = delete;

  void operator()(const Range& part) const {
    HappensAfter(this);
    (*body_)(part);
    HappensBefore(end_);
    HappensBefore(this);
  }

 private:
  const Body* body_;
  char* end_;  // every run -> the caller's code after the loop
};

}  // namespace internal

// tbb::parallel_for(range, body): body(const Range&) for sub-ranges of `range`.
template <typename Range, typename Body>
void ParallelFor(const Range& range, const Body& body) {
  char end = 0;
  tbb::parallel_for(range, internal::AnnouncedBody<Range, Body>(&body, &end));
  HappensAfter(&end);
}

// tbb::parallel_for(first, last, body): body(i) for every i in [first, last).
template <typename Index, typename Body>
void ParallelFor(Index first, Index last, const Body& body) {
  ParallelFor(tbb::blocked_range<Index>(first, last), [&body](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i != r.end(); ++i) body(i);
  });
}

}  // namespace hl::base
