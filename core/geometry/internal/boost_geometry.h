// Boost.Geometry types for hl_geometry's own .cc files only: Boost stays out of the public headers
// (hl_geometry links Boost::headers privately).
#pragma once

#include <cstdint>

// GCC 12 reports Boost 1.74's rescale policy (get_rescale_policy's factor) as maybe uninitialised
// once the overlay is inlined: the factor is left unset only for two empty inputs, which never use
// it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/geometry/algorithms/union.hpp>
#include <boost/geometry/core/exception.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace hl::geometry::internal {

// Points on an integer grid (a weld grid's cells; x is world x, y world z): Boost.Geometry's
// overlay decides sides exactly there, so edges that two triangles share stay shared after it
// merges collinear vertices. Rings counter-clockwise and closed (the last point repeats the first).
using GridPoint = boost::geometry::model::point<int64_t, 2, boost::geometry::cs::cartesian>;
using GridPolygon =
    boost::geometry::model::polygon<GridPoint, /*ClockWise=*/false, /*Closed=*/true>;
using GridMultiPolygon = boost::geometry::model::multi_polygon<GridPolygon>;

}  // namespace hl::geometry::internal
