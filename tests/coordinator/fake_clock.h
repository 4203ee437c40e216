// A clock the coordinator's tests move by hand (leases, heartbeats, retention).
#pragma once

#include "absl/time/time.h"
#include "coordinator/clock.h"

namespace hl::coordinator {

// Not thread-safe: for tests that drive the scheduler or its managers from one thread.
class FakeClock final : public Clock {
 public:
  absl::Time Now() const override { return now_; }
  void Advance(absl::Duration d) { now_ += d; }

 private:
  absl::Time now_ = absl::FromUnixSeconds(1'000'000);
};

}  // namespace hl::coordinator
