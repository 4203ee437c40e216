// What a long-running process asks of its allocator: gperftools' tcmalloc, which the hyperlayout
// binary links (tests need not; on another allocator both calls do nothing).
#pragma once

#include <cstddef>

namespace hl::base {

// Bounds the free memory all threads' caches may hold together (tcmalloc's default: 32 MB). A
// server of many threads, each allocating now and then, would otherwise keep their caches full
// between jobs. Call once, at start.
void LimitThreadCaches(size_t bytes);

// Hands the allocator's free pages back to the system.
void ReleaseFreeMemory();

}  // namespace hl::base
