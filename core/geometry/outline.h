// The outline of a floor given as triangles (3D-FRONT's Floor meshes): the outer boundary of the
// triangles' union as a Polygon. Pure functions, thread-safe.
#pragma once

#include <array>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/geometry/geometry.h"

namespace hl::geometry {

// Outer boundary of the union of `triangles` (either orientation) [m]:
// - Vertices in one cell of a `weld_m` grid are one vertex, at the coordinates first listed; a
//   vertex within weld_m of one listed in a neighbouring cell joins that one. Triangles that
//   collapse, or whose area is below weld_m^2, are left out; a vertex within weld_m / 2 of a
//   triangle's edge splits it (a T-junction).
// - The union is Boost.Geometry's (boost::geometry::union_, on the weld grid's integer cells, where
//   its side tests are exact); of several disconnected pieces the one of largest area is kept,
//   holes are dropped. The outline's vertices are the welded input vertices.
// - The result is counter-clockwise, without a repeated closing vertex, without vertices closer
//   than `weld_m` to a neighbour or collinear with their neighbours (sine of the turn <= 1e-4).
//   It starts where the mesh's own vertex order starts: at the boundary edge whose two endpoints
//   were listed first (edges split at vertices lying on them, endpoints compared by the order of
//   first listing, the lower of the two first), or the first kept vertex after its start.
// InvalidArgument when a vertex is not finite or lies beyond 2^30 weld_m of the origin (about
// 107 km for the default), when no triangle has area, no piece has area or the outline is not a
// valid Polygon (Polygon::Validate's message).
[[nodiscard]] absl::StatusOr<Polygon> UnionOutline(absl::Span<const std::array<Vec2, 3>> triangles,
                                                   double weld_m = 1e-4);

}  // namespace hl::geometry
