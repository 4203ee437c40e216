#include "coordinator/clock.h"

namespace hl::coordinator {

absl::Time SteadyNow() {
  static const RealClock* const clock = new RealClock();
  return clock->Now();
}

}  // namespace hl::coordinator
