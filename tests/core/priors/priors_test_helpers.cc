#include "tests/core/priors/priors_test_helpers.h"

#include <cmath>

#include "core/geometry/geometry.h"

namespace hl::priors::testing {

double Normal(base::Rng& rng) {
  const double u1 = 1.0 - rng.Uniform();  // (0, 1]
  const double u2 = rng.Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * geometry::kPi * u2);
}

scene::Model MakeModel(const std::string& id, scene::Tier tier, bool dominant, double size_x,
                       double size_y, double size_z) {
  scene::Model m;
  m.id = id;
  m.category = id;
  m.tier = tier;
  m.dominant = dominant;
  m.bbox = {{-size_x / 2, 0, -size_z / 2}, {size_x / 2, size_y, size_z / 2}};
  return m;
}

scene::Object MakeObject(const std::string& id, const std::string& model, double x, double z,
                         double theta, double y, scene::Vec3 scale) {
  scene::Object o;
  o.id = id;
  o.model_id = model;
  o.scale = scale;
  o.transform = {x, y, z, theta};
  return o;
}

scene::Room RectRoom(const std::string& id, double width, double depth) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon({{0, 0}, {width, 0}, {width, depth}, {0, depth}});
  return room;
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
