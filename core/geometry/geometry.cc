#include "core/geometry/geometry.h"

#include <algorithm>
#include <limits>

#include "absl/strings/str_format.h"

namespace hl::geometry {
namespace {

// Area of a closed polyline given as vertices (shoelace), signed.
double ShoelaceArea(const std::vector<Vec2>& v) {
  double twice = 0;
  for (size_t i = 0, n = v.size(); i < n; ++i) twice += Cross(v[i], v[(i + 1) % n]);
  return twice / 2;
}

// Clips `subject` (any simple polygon) by the half-plane left of the directed line a->b
// (Sutherland-Hodgman). The clipped area is exact for non-convex subjects even though the result
// may contain zero-width bridges.
std::vector<Vec2> ClipHalfPlane(const std::vector<Vec2>& subject, Vec2 a, Vec2 b) {
  std::vector<Vec2> out;
  const size_t n = subject.size();
  if (n == 0) return out;
  out.reserve(n + 4);
  const Vec2 dir = b - a;
  auto side = [&](Vec2 p) { return Cross(dir, p - a); };
  for (size_t i = 0; i < n; ++i) {
    const Vec2 p = subject[i];
    const Vec2 q = subject[(i + 1) % n];
    const double sp = side(p);
    const double sq = side(q);
    if (sp >= 0) out.push_back(p);
    if ((sp >= 0) != (sq >= 0)) {
      const double t = sp / (sp - sq);
      out.push_back(p + (q - p) * t);
    }
  }
  return out;
}

double Orient(Vec2 a, Vec2 b, Vec2 c) { return Cross(b - a, c - a); }

bool OnSegment(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) - 1e-12 <= p.x && p.x <= std::max(a.x, b.x) + 1e-12 &&
         std::min(a.z, b.z) - 1e-12 <= p.z && p.z <= std::max(a.z, b.z) + 1e-12;
}

// Projects box onto axis: returns half-width of the projection.
// Half the extent along `axis` of a box with half extents `half` along its unit axes `ax`, `az`.
double ProjectedRadius(Vec2 half, Vec2 ax, Vec2 az, Vec2 axis) {
  return half.x * std::abs(Dot(ax, axis)) + half.z * std::abs(Dot(az, axis));
}

}  // namespace

double WrapAngle(double theta) {
  if (!std::isfinite(theta)) return theta;
  double t = std::fmod(theta, 2 * kPi);
  if (t <= -kPi) t += 2 * kPi;
  if (t > kPi) t -= 2 * kPi;
  return t;
}

Vec2 Rotate(Vec2 v, double theta) { return Rotate(v, std::cos(theta), std::sin(theta)); }

Vec3 Rotate(const Vec3& v, const Quaternion& q) {
  // v' = v + 2w (u x v) + 2 u x (u x v) with u = (q.x, q.y, q.z): q v q* expanded for unit q.
  const Vec3 u{q.x, q.y, q.z};
  auto cross = [](const Vec3& a, const Vec3& b) {
    return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  };
  const Vec3 t = cross(u, v);
  const Vec3 t2 = cross(u, t);
  return {v.x + 2 * (q.w * t.x + t2.x), v.y + 2 * (q.w * t.y + t2.y), v.z + 2 * (q.w * t.z + t2.z)};
}

double YawFromQuaternion(const Quaternion& q) {
  // The rotated local x axis is (1 - 2(y^2 + z^2), 2(xy + wz), 2(xz - wy)); the design's rotation
  // sends (1, 0) to (cos t, -sin t).
  return WrapAngle(std::atan2(-2 * (q.x * q.z - q.w * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)));
}

bool Overlaps(const Aabb2& a, const Aabb2& b, double clearance) {
  return a.min.x - clearance < b.max.x && b.min.x < a.max.x + clearance &&
         a.min.z - clearance < b.max.z && b.min.z < a.max.z + clearance;
}

Vec2 Obb::AxisX() const { return Rotate({1, 0}, theta); }
Vec2 Obb::AxisZ() const { return Rotate({0, 1}, theta); }
ObbAxes Obb::Axes() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {Rotate({1, 0}, c, s), Rotate({0, 1}, c, s)};
}

std::array<Vec2, 4> Obb::Corners() const { return Corners(Axes()); }

std::array<Vec2, 4> Obb::Corners(const ObbAxes& axes) const {
  const Vec2 ax = axes[0] * half.x;
  const Vec2 az = axes[1] * half.z;
  // Counter-clockwise for any theta: Rotate() is a proper rotation (determinant 1).
  return {center - ax - az, center + ax - az, center + ax + az, center - ax + az};
}

Aabb2 Obb::Bounds() const { return Bounds(Axes()); }

Aabb2 Obb::Bounds(const ObbAxes& axes) const {
  // AxisX() = (cos, -sin) and AxisZ() = (sin, cos), exactly (Rotate of unit vectors).
  const double c = std::abs(axes[0].x), s = std::abs(axes[1].x);
  const double rx = half.x * c + half.z * s;
  const double rz = half.x * s + half.z * c;
  return {{center.x - rx, center.z - rz}, {center.x + rx, center.z + rz}};
}

bool Overlaps(const Obb& a, const Obb& b, double clearance) {
  return Overlaps(a, a.Axes(), b, b.Axes(), clearance);
}

bool Overlaps(const Obb& a, const ObbAxes& a_axes, const Obb& b, const ObbAxes& b_axes,
              double clearance) {
  const Vec2 d = b.center - a.center;
  const Vec2 axes[4] = {a_axes[0], a_axes[1], b_axes[0], b_axes[1]};
  for (const Vec2& axis : axes) {
    const double ra = ProjectedRadius(a.half, axes[0], axes[1], axis) + clearance;
    const double rb = ProjectedRadius(b.half, axes[2], axes[3], axis);
    if (std::abs(Dot(d, axis)) >= ra + rb) return false;
  }
  return true;
}

double ConvexIntersectionArea(const std::vector<Vec2>& subject, const std::vector<Vec2>& clip) {
  std::vector<Vec2> poly = subject;
  for (size_t i = 0, n = clip.size(); i < n && !poly.empty(); ++i) {
    poly = ClipHalfPlane(poly, clip[i], clip[(i + 1) % n]);
  }
  return poly.size() < 3 ? 0.0 : std::abs(ShoelaceArea(poly));
}

double OverlapArea(const Obb& a, const Obb& b) {
  if (!Overlaps(a, b)) return 0;
  const auto ca = a.Corners();
  const auto cb = b.Corners();
  return ConvexIntersectionArea({ca.begin(), ca.end()}, {cb.begin(), cb.end()});
}

bool Contains(const Obb& box, Vec2 p) {
  const Vec2 d = p - box.center;
  const auto [ax, az] = box.Axes();
  return std::abs(Dot(d, ax)) <= box.half.x + 1e-12 && std::abs(Dot(d, az)) <= box.half.z + 1e-12;
}

Polygon::Polygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {
  if (vertices_.empty()) return;
  bounds_ = {vertices_[0], vertices_[0]};
  for (const Vec2& v : vertices_) {
    bounds_.min.x = std::min(bounds_.min.x, v.x);
    bounds_.min.z = std::min(bounds_.min.z, v.z);
    bounds_.max.x = std::max(bounds_.max.x, v.x);
    bounds_.max.z = std::max(bounds_.max.z, v.z);
  }
}

Vec2 Polygon::InwardNormal(size_t i) const {
  const Vec2 e = EdgeEnd(i) - EdgeStart(i);
  const double len = Length(e);
  if (len == 0) return {0, 0};
  // For a counter-clockwise polygon the interior is to the left of each edge.
  return Vec2{-e.z, e.x} * (1 / len);
}

double Polygon::SignedArea() const { return ShoelaceArea(vertices_); }
double Polygon::Area() const { return std::abs(SignedArea()); }

Polygon Polygon::CounterClockwise() const {
  if (SignedArea() >= 0) return *this;
  std::vector<Vec2> v(vertices_.rbegin(), vertices_.rend());
  return Polygon(std::move(v));
}

absl::Status Polygon::Validate() const {
  const size_t n = vertices_.size();
  if (n < 3) {
    return absl::InvalidArgumentError(
        absl::StrFormat("polygon has %d vertices, needs at least 3", n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(vertices_[i].x) || !std::isfinite(vertices_[i].z)) {
      return absl::InvalidArgumentError(absl::StrFormat("polygon vertex %d is not finite", i));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (Distance(EdgeStart(i), EdgeEnd(i)) < 1e-9) {
      return absl::InvalidArgumentError(
          absl::StrFormat("polygon edge %d (vertex %d to %d) has zero length", i, i, (i + 1) % n));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back onto each other.
        const size_t shared = (j == i + 1) ? j : i;
        const Vec2 p = vertices_[shared];
        const Vec2 a = vertices_[(shared + n - 1) % n];
        const Vec2 b = vertices_[(shared + 1) % n];
        if (std::abs(Orient(a, p, b)) < 1e-12 && Dot(a - p, b - p) > 0) {
          return absl::InvalidArgumentError(
              absl::StrFormat("polygon folds back on itself at vertex %d", shared));
        }
        continue;
      }
      if (SegmentsIntersect(EdgeStart(i), EdgeEnd(i), EdgeStart(j), EdgeEnd(j))) {
        return absl::InvalidArgumentError(
            absl::StrFormat("polygon crosses itself: edge %d intersects edge %d", i, j));
      }
    }
  }
  if (Area() < 1e-6) return absl::InvalidArgumentError("polygon has zero area");
  return absl::OkStatus();
}

bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = Orient(c, d, a);
  const double d2 = Orient(c, d, b);
  const double d3 = Orient(a, b, c);
  const double d4 = Orient(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  if (d1 == 0 && OnSegment(c, d, a)) return true;
  if (d2 == 0 && OnSegment(c, d, b)) return true;
  if (d3 == 0 && OnSegment(a, b, c)) return true;
  if (d4 == 0 && OnSegment(a, b, d)) return true;
  return false;
}

double DistanceToSegment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = Dot(ab, ab);
  double t = len2 > 0 ? Dot(p - a, ab) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return Distance(p, a + ab * t);
}

bool Contains(const Polygon& polygon, Vec2 p) {
  const auto& v = polygon.vertices();
  const size_t n = v.size();
  bool inside = false;
  // An edge whose bounding box is farther than 1e-6 from `p` along x or z is farther than the
  // 1e-9 of the boundary test too: its distance need not be taken (the same answers, faster on a
  // polygon of many vertices).
  constexpr double kNear = 1e-6;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const bool near =
        p.x >= std::min(v[i].x, v[j].x) - kNear && p.x <= std::max(v[i].x, v[j].x) + kNear &&
        p.z >= std::min(v[i].z, v[j].z) - kNear && p.z <= std::max(v[i].z, v[j].z) + kNear;
    if (near && DistanceToSegment(p, v[j], v[i]) <= 1e-9) return true;
    if ((v[i].z > p.z) != (v[j].z > p.z)) {
      const double x = v[j].x + (p.z - v[j].z) * (v[i].x - v[j].x) / (v[i].z - v[j].z);
      if (p.x < x) inside = !inside;
    }
  }
  return inside;
}

bool Contains(const Polygon& polygon, const Obb& box, double tolerance) {
  return Contains(polygon, box, box.Axes(), tolerance);
}

bool Contains(const Polygon& polygon, const Obb& box, const ObbAxes& axes, double tolerance) {
  const Aabb2 bb = box.Bounds(axes);
  const Aabb2 pb = polygon.Bounds();
  if (bb.min.x < pb.min.x - tolerance || bb.max.x > pb.max.x + tolerance ||
      bb.min.z < pb.min.z - tolerance || bb.max.z > pb.max.z + tolerance) {
    return false;
  }
  // Shrink the box by the tolerance, then: all corners inside and no polygon vertex strictly inside
  // the box (for a simple polygon this, with the corners, rules out an edge crossing the box).
  Obb inner = box;
  inner.half.x = std::max(0.0, box.half.x - tolerance);
  inner.half.z = std::max(0.0, box.half.z - tolerance);
  const auto corners = inner.Corners(axes);  // inner turns as box does
  for (const Vec2& c : corners) {
    if (!Contains(polygon, c)) return false;
  }
  const auto [ax, az] = axes;
  for (const Vec2& v : polygon.vertices()) {
    const Vec2 d = v - inner.center;
    if (std::abs(Dot(d, ax)) < inner.half.x - 1e-12 &&
        std::abs(Dot(d, az)) < inner.half.z - 1e-12) {
      return false;
    }
  }
  // An edge may still pass through the box between two outside vertices (a thin notch): test edges
  // against the box's sides.
  // Only an edge whose bounding box meets the box's can cross it or have its midpoint inside.
  // (A negative tolerance grows the inner box past the box, its bounds by up to sqrt(2) times as
  // much: the margin grows with it.)
  const double margin = 1e-6 + 2 * std::max(0.0, -tolerance);
  const auto& pv = polygon.vertices();
  for (size_t i = 0; i < pv.size(); ++i) {
    const Vec2 a = pv[i];
    const Vec2 b = pv[(i + 1) % pv.size()];
    if (std::max(a.x, b.x) < bb.min.x - margin || std::min(a.x, b.x) > bb.max.x + margin ||
        std::max(a.z, b.z) < bb.min.z - margin || std::min(a.z, b.z) > bb.max.z + margin) {
      continue;
    }
    const Vec2 mid = (a + b) * 0.5;
    const Vec2 dm = mid - inner.center;
    if (std::abs(Dot(dm, ax)) < inner.half.x - 1e-9 &&
        std::abs(Dot(dm, az)) < inner.half.z - 1e-9) {
      return false;
    }
    for (int k = 0; k < 4; ++k) {
      const Vec2 c = corners[k];
      const Vec2 d = corners[(k + 1) % 4];
      const double o1 = Orient(c, d, a), o2 = Orient(c, d, b);
      const double o3 = Orient(a, b, c), o4 = Orient(a, b, d);
      if (((o1 > 1e-12 && o2 < -1e-12) || (o1 < -1e-12 && o2 > 1e-12)) &&
          ((o3 > 1e-12 && o4 < -1e-12) || (o3 < -1e-12 && o4 > 1e-12))) {
        return false;
      }
    }
  }
  return true;
}

double IntersectionArea(const Polygon& polygon, const Obb& box) {
  const auto c = box.Corners();
  std::vector<Vec2> clipped = polygon.CounterClockwise().vertices();
  for (int i = 0; i < 4 && !clipped.empty(); ++i)
    clipped = ClipHalfPlane(clipped, c[i], c[(i + 1) % 4]);
  return clipped.size() < 3 ? 0.0 : std::abs(ShoelaceArea(clipped));
}

bool Overlaps(const Polygon& polygon, const Obb& box, double clearance) {
  Obb grown = box;
  grown.half.x += clearance;
  grown.half.z += clearance;
  return IntersectionArea(polygon, grown) > 1e-12;
}

}  // namespace hl::geometry
