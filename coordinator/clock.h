// Time for the coordinator's leases and heartbeats, handed in so tests can drive it.
#pragma once

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace hl::coordinator {

// Thread-safe implementations only.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual absl::Time Now() const = 0;
};

// The system clock. Thread-safe, stateless.
class RealClock final : public Clock {
 public:
  absl::Time Now() const override { return absl::Now(); }
};

}  // namespace hl::coordinator
