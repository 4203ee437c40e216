// The coordinator's clock follows the monotonic clock from the system time it started with, so
// that a step of the system clock afterwards does not move it.
#include "coordinator/clock.h"

#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

TEST(RealClockTest, AdvancesWithTheMonotonicClockFromTheTimeItStartedWith) {
  // Made an hour "ago" by the system clock: as if that clock had been stepped forward an hour
  // since. The coordinator's time stays an hour behind it, so no lease expires for the step.
  const RealClock clock(absl::Now() - absl::Hours(1));
  const absl::Duration behind = absl::Now() - clock.Now();
  EXPECT_GT(behind, absl::Minutes(59));
  EXPECT_LT(behind, absl::Minutes(61));
  absl::Time last = clock.Now();
  for (int i = 0; i < 10000; ++i) {
    const absl::Time now = clock.Now();
    ASSERT_GE(now, last);
    last = now;
  }
  const absl::Time before = clock.Now();
  absl::SleepFor(absl::Milliseconds(20));
  EXPECT_GE(clock.Now() - before, absl::Milliseconds(20));
}

TEST(RealClockTest, SteadyNowStartsAtTheSystemTime) {
  EXPECT_LT(absl::AbsDuration(SteadyNow() - absl::Now()), absl::Seconds(1));
}

}  // namespace
}  // namespace hl::coordinator
