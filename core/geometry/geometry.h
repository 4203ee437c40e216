// 2D geometry on the floor plane (world XZ), metres and radians. Value types and free functions;
// everything here is immutable once built and safe to share between threads.
//
// Rotation convention (design 2, Three.js rotation.y): a point (x, z) rotated by theta becomes
//   x' = cos(theta) x + sin(theta) z,   z' = -sin(theta) x + cos(theta) z.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "absl/status/status.h"

namespace hl::geometry {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
double WrapAngle(double theta);

struct Vec2 {
  double x = 0;  // world x [m]
  double z = 0;  // world z [m]

  friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.z + b.z}; }
  friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.z - b.z}; }
  friend Vec2 operator*(Vec2 a, double s) { return {a.x * s, a.z * s}; }
  friend Vec2 operator*(double s, Vec2 a) { return {a.x * s, a.z * s}; }
  friend bool operator==(Vec2 a, Vec2 b) = default;
};

inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.z * b.z; }
// z-component of the 3D cross product (a.x, 0, a.z) x ... taken in the (x, z) plane as a 2D
// cross: positive when b is counter-clockwise from a in the x-right, z-up picture.
inline double Cross(Vec2 a, Vec2 b) { return a.x * b.z - a.z * b.x; }
inline double Length(Vec2 a) { return std::sqrt(Dot(a, a)); }
inline double Distance(Vec2 a, Vec2 b) { return Length(a - b); }
// Rotates by theta in the design's convention.
Vec2 Rotate(Vec2 v, double theta);
// The same with cos(theta) and sin(theta) given: for many vectors turned by one angle.
inline Vec2 Rotate(Vec2 v, double cos_theta, double sin_theta) {
  return {cos_theta * v.x + sin_theta * v.z, -sin_theta * v.x + cos_theta * v.z};
}

// A point or direction in world space [m]: y up, the floor plane is (x, z).
struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

// A rotation in world space as a unit quaternion [x, y, z, w] (w the scalar part), as 3D-FRONT's
// `rot` stores it. The functions below assume unit length; normalise on input.
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};

// q v q* for unit q.
Vec3 Rotate(const Vec3& v, const Quaternion& q);
// The rotation about +Y [rad] in the design's convention (the yaw of q's rotated local x axis,
// its tilt out of the floor plane ignored), in (-pi, pi]. For a pure rotation by angle a about +Y,
// q = [0, sin(a / 2), 0, cos(a / 2)], the result is WrapAngle(a).
double YawFromQuaternion(const Quaternion& q);

// Axis-aligned rectangle on the floor.
struct Aabb2 {
  Vec2 min;
  Vec2 max;
  double Width() const { return max.x - min.x; }
  double Depth() const { return max.z - min.z; }
  double Area() const { return Width() * Depth(); }
  Vec2 Center() const { return (min + max) * 0.5; }
};
bool Overlaps(const Aabb2& a, const Aabb2& b, double clearance = 0);

// An oriented box's unit local x and z axes in world coordinates (Obb::Axes).
using ObbAxes = std::array<Vec2, 2>;

// Oriented box: a footprint. Local x spans [-half.x, half.x], local z spans [-half.z, half.z];
// world = Rotate(local, theta) + center. The box's "front" is its local +z.
struct Obb {
  Vec2 center;
  Vec2 half;         // half extents along local x and z [m], >= 0
  double theta = 0;  // [rad]

  double Area() const { return 4 * half.x * half.z; }
  // Corners counter-clockwise in (x, z) when theta = 0 is drawn x-right, z-up.
  std::array<Vec2, 4> Corners() const;
  Aabb2 Bounds() const;
  // Unit local axes in world coordinates.
  Vec2 AxisX() const;
  Vec2 AxisZ() const;
  // Both axes from one cos and sin of theta: the bits of AxisX() and AxisZ(). The overloads below
  // take them, for a box tested many times (the trigonometry is most of a test's cost); each gives
  // the bits of the overload without.
  ObbAxes Axes() const;
  std::array<Vec2, 4> Corners(const ObbAxes& axes) const;
  Aabb2 Bounds(const ObbAxes& axes) const;
};

// Separating-axis test: true when `a` grown by `clearance` [m] on every side intersects `b` with
// positive area. Touching boxes do not overlap at clearance 0.
bool Overlaps(const Obb& a, const Obb& b, double clearance = 0);
// The same with the boxes' Axes() given.
bool Overlaps(const Obb& a, const ObbAxes& a_axes, const Obb& b, const ObbAxes& b_axes,
              double clearance = 0);
// Area of a and b's intersection [m^2].
double OverlapArea(const Obb& a, const Obb& b);
bool Contains(const Obb& box, Vec2 p);

// A simple polygon, counter-clockwise (positive signed area in the x-right, z-up picture),
// non-convex allowed. Room floors are polygons.
class Polygon {
 public:
  Polygon() = default;
  explicit Polygon(std::vector<Vec2> vertices);

  const std::vector<Vec2>& vertices() const { return vertices_; }
  size_t size() const { return vertices_.size(); }
  // Edge i runs from vertex i to vertex i+1 (mod size).
  Vec2 EdgeStart(size_t i) const { return vertices_[i]; }
  Vec2 EdgeEnd(size_t i) const { return vertices_[(i + 1) % vertices_.size()]; }
  // Unit normal of edge i pointing into the polygon (requires counter-clockwise order).
  Vec2 InwardNormal(size_t i) const;

  double SignedArea() const;
  double Area() const;
  Aabb2 Bounds() const { return bounds_; }

  // OK for a simple polygon with >= 3 vertices, finite coordinates, no zero-length edge, no two
  // non-adjacent edges touching and non-zero area. The message names the failing vertex or edges.
  absl::Status Validate() const;
  // Returns the polygon with counter-clockwise order (reversed when given clockwise).
  Polygon CounterClockwise() const;

 private:
  std::vector<Vec2> vertices_;
  Aabb2 bounds_;
};

// Point in polygon (boundary points count as inside, within 1e-9 m).
bool Contains(const Polygon& polygon, Vec2 p);
// True when `box` lies inside `polygon` up to `tolerance` [m]: every corner inside and no polygon
// edge crossing into the box's interior (catches the reflex corner of an L-shaped room).
bool Contains(const Polygon& polygon, const Obb& box, double tolerance = 1e-6);
// The same with the box's Axes() given.
bool Contains(const Polygon& polygon, const Obb& box, const ObbAxes& axes, double tolerance = 1e-6);
// Area of box ∩ polygon [m^2] (non-convex polygons allowed).
double IntersectionArea(const Polygon& polygon, const Obb& box);
// Area of the box outside the polygon [m^2].
inline double AreaOutside(const Polygon& polygon, const Obb& box) {
  return box.Area() - IntersectionArea(polygon, box);
}
// True when the box's interior, grown by clearance, overlaps the polygon's interior.
bool Overlaps(const Polygon& polygon, const Obb& box, double clearance = 0);

// Segment helpers.
double DistanceToSegment(Vec2 p, Vec2 a, Vec2 b);
// True when closed segments [a, b] and [c, d] share a point.
bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

// Area of a convex polygon clipped by another convex polygon (both counter-clockwise).
double ConvexIntersectionArea(const std::vector<Vec2>& subject, const std::vector<Vec2>& clip);

}  // namespace hl::geometry
