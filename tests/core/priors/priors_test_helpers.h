// Small builders shared by the priors tests: hand-made models, objects, rooms and samples.
#pragma once

#include <string>
#include <vector>

#include "core/base/random.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors::testing {

// A standard normal deviate (Box-Muller) from `rng`.
double Normal(base::Rng& rng);

// A model whose AABB is centred on the origin in x and z, standing on y = 0.
scene::Model MakeModel(const std::string& id, scene::Tier tier, bool dominant, double size_x,
                       double size_y, double size_z);

scene::Object MakeObject(const std::string& id, const std::string& model, double x, double z,
                         double theta, double y = 0, scene::Vec3 scale = {1, 1, 1});

// Axis-aligned rectangular room [0, width] x [0, depth], counter-clockwise.
scene::Room RectRoom(const std::string& id, double width, double depth);

// `count` poses drawn around `center` with per-axis standard deviation `sigma` (angle too).
std::vector<RelativePose> GaussianCluster(base::Rng& rng, const RelativePose& center, double sigma,
                                          size_t count);

}  // namespace hl::priors::testing
