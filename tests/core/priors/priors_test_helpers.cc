#include "tests/core/priors/priors_test_helpers.h"

#include <cmath>

#include "core/geometry/geometry.h"

namespace hl::priors::testing {

double Normal(base::Rng& rng) {
  const double u1 = 1.0 - rng.Uniform();  // (0, 1]
  const double u2 = rng.Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * geometry::kPi * u2);
}

std::vector<RelativePose> GaussianCluster(base::Rng& rng, const RelativePose& center, double sigma,
                                          size_t count) {
  std::vector<RelativePose> out;
  out.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    out.push_back({center.x + sigma * Normal(rng), center.y + sigma * Normal(rng),
                   center.z + sigma * Normal(rng),
                   geometry::WrapAngle(center.theta + sigma * Normal(rng))});
  }
  return out;
}

}  // namespace hl::priors::testing
