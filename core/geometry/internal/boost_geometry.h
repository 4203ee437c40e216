// Boost.Geometry's view of the geometry types, for hl_geometry's own .cc files only: Boost stays
// out of the public headers (hl_geometry links Boost::headers privately).
#pragma once

#include <cstdint>

// GCC 12 reports Boost 1.74's rescale policy (robust_policy's factor) as maybe uninitialised once
// the overlay is inlined; it is set on every path that reads it.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <boost/geometry/algorithms/union.hpp>
#include <boost/geometry/core/exception.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/register/point.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include "core/geometry/geometry.h"

// Vec2 as a Cartesian point: Boost's x is world x, its y world z (counter-clockwise agrees).
BOOST_GEOMETRY_REGISTER_POINT_2D(hl::geometry::Vec2, double, boost::geometry::cs::cartesian, x, z)

namespace hl::geometry::internal {

// Counter-clockwise, closed rings (the last point repeats the first).
using BoostPolygon = boost::geometry::model::polygon<Vec2, /*ClockWise=*/false, /*Closed=*/true>;
using BoostMultiPolygon = boost::geometry::model::multi_polygon<BoostPolygon>;

// Points on an integer grid (a weld grid's cells): Boost.Geometry's overlay decides sides exactly
// there, so edges that two triangles share stay shared after it merges collinear vertices.
using GridPoint = boost::geometry::model::point<int64_t, 2, boost::geometry::cs::cartesian>;
using GridPolygon =
    boost::geometry::model::polygon<GridPoint, /*ClockWise=*/false, /*Closed=*/true>;
using GridMultiPolygon = boost::geometry::model::multi_polygon<GridPolygon>;

}  // namespace hl::geometry::internal
