// Wall priors (design 3.5, the data-driven form of the paper's "liftings", section 5.2): how far a
// dominant's group stands from its nearest wall and how it is turned relative to that wall.
//
// Pure functions; thread-safe. Rooms are processed in parallel (TBB) and merged in room order.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "absl/types/span.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

struct WallPriorOptions {
  // At most this many samples are kept per dominant model (a seeded subsample keeping corpus
  // order). 0: keep all. [samples]
  size_t max_wall_samples = 256;
  uint64_t seed = 0;
};

// One sample for `dominant` (placed in `room`, using model box `bbox`).
//
// The group's back is taken as the back side (local -z) of the dominant's world footprint; its
// midpoint is the reference point. The nearest wall is the polygon edge nearest that point (lowest
// edge index on ties). distance = the point's distance to that edge, 0 when the point lies outside
// the polygon (the dominant pokes into the wall). orientation = wrap(theta - phi), where phi is the
// direction angle of the edge's inward normal n (phi = atan2(n.x, n.z): the theta whose local +z,
// the front, points along n). So orientation 0 faces straight into the room.
// nullopt when the room's polygon has fewer than 3 vertices.
std::optional<WallSample> WallSampleOf(const scene::Room& room, const scene::Object& dominant,
                                       const scene::Aabb3& bbox);

// Per dominant model (Model::dominant in the catalog), sorted by model id, the samples of every
// object of that model in `rooms`, in room then object order (subsampled as the options say).
// Objects whose model is unknown to the catalog are skipped.
std::vector<WallPriors> ExtractWallPriors(absl::Span<const scene::Room* const> rooms,
                                          const scene::ModelCatalog& catalog,
                                          const WallPriorOptions& options);
std::vector<WallPriors> ExtractWallPriors(absl::Span<const scene::Room> rooms,
                                          const scene::ModelCatalog& catalog,
                                          const WallPriorOptions& options);

}  // namespace hl::priors
