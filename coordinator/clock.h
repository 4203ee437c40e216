// Time for the coordinator's leases and heartbeats, handed in so tests can drive it.
#pragma once

#include <chrono>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace hl::coordinator {

// Thread-safe implementations only.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual absl::Time Now() const = 0;
};

// The system clock's time when it was made, advanced by the monotonic clock: a step of the system
// clock (NTP stepping it, an operator, a virtual machine resumed) neither expires every lease and
// heartbeat and idle timeout at once nor keeps them from expiring. Thread-safe.
class RealClock final : public Clock {
 public:
  RealClock() : RealClock(absl::Now()) {}
  // From `wall` now (a test stands for a system clock stepped since).
  explicit RealClock(absl::Time wall) : wall_(wall), start_(std::chrono::steady_clock::now()) {}

  absl::Time Now() const override {
    return wall_ + absl::FromChrono(std::chrono::steady_clock::now() - start_);
  }

 private:
  const absl::Time wall_;
  const std::chrono::steady_clock::time_point start_;
};

// The process's RealClock (made at its first use): what the coordinator's timeouts are measured
// with, the scheduler's leases and heartbeats as much as its services' idle submissions.
absl::Time SteadyNow();

}  // namespace hl::coordinator
