#include "core/corpus/internal/room_builder.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/corpus/internal/catalog.h"

namespace hl::corpus::internal {
namespace {

using geometry::Obb;
using geometry::Vec2;
using scene::Tier;
using scene::Transform;

constexpr double kPosSigma = 0.025;                        // secondaries' position noise [m]
constexpr double kPosClamp = 0.06;                         // noise truncated here [m]
constexpr double kAngleSigma = 2.0 * geometry::kPi / 180;  // [rad]
constexpr double kAngleClamp = 5.0 * geometry::kPi / 180;  // [rad]
constexpr double kSurfaceSigma = 0.01;                     // objects on furniture [m]
constexpr double kOutlierRate = 0.03;                      // share of secondaries off their rule
constexpr double kGroupClearance = 0.05;   // between floor furniture of different groups [m]
constexpr double kMemberClearance = 0.01;  // between floor members of one group [m]
constexpr double kOpeningDepth = 0.12;     // door/window boxes behind the wall line [m]
constexpr double kWindowZoneDepth = 0.5;   // tall furniture keeps this far from windows [m]
constexpr double kWallObjectGap = 0.002;   // pictures hang this far off the wall [m]

double Round4(double v) { return std::round(v * 1e4) / 1e4; }
double Round5(double v) { return std::round(v * 1e5) / 1e5; }

Transform RoundPose(Transform t) {
  return {Round4(t.x), Round4(t.y), Round4(t.z), Round5(geometry::WrapAngle(t.theta))};
}

// Standard normal by Box-Muller from the project's generator.
double Gaussian(base::Rng& rng) {
  const double u1 = 1.0 - rng.Uniform();  // (0, 1]
  const double u2 = rng.Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * geometry::kPi * u2);
}

double Noise(base::Rng& rng, double sigma, double clamp) {
  return std::clamp(sigma * Gaussian(rng), -clamp, clamp);
}

Obb BoxAlongWall(const Wall& w, double offset, double width, double inward, double depth) {
  const Vec2 c = w.a + w.dir * (offset + width / 2) + w.normal * inward;
  return Obb{c, {width / 2, depth / 2}, w.theta};
}

}  // namespace

RoomBuilder::RoomBuilder(std::string room_id, std::string type, geometry::Polygon shape,
                         double height) {
  room_.id = std::move(room_id);
  room_.type = std::move(type);
  room_.shape = std::move(shape);
  room_.height = height;
  for (size_t i = 0; i < room_.shape.size(); ++i) {
    Wall w;
    w.a = room_.shape.EdgeStart(i);
    w.b = room_.shape.EdgeEnd(i);
    w.length = geometry::Distance(w.a, w.b);
    w.dir = (w.b - w.a) * (1.0 / w.length);
    w.normal = room_.shape.InwardNormal(i);
    w.theta = std::atan2(w.normal.x, w.normal.z);
    walls_.push_back(w);
  }
}

bool RoomBuilder::AddOpening(scene::OpeningKind kind, int wall, double offset, double width,
                             double bottom, double top) {
  const Wall& w = walls_[wall];
  if (offset < 0.15 || offset + width > w.length - 0.15) return false;
  const Obb box = BoxAlongWall(w, offset, width, -kOpeningDepth / 2, kOpeningDepth);
  for (size_t i = 0; i < opening_boxes_.size(); ++i) {
    if (geometry::Overlaps(box, opening_boxes_[i], 0.3)) return false;
  }
  const bool door = kind == scene::OpeningKind::kDoor;
  scene::Opening opening;
  opening.kind = kind;
  opening.id = door ? absl::StrCat(room_.id, "_door", doors_++)
                    : absl::StrCat(room_.id, "_window", windows_++);
  const geometry::Aabb2 plan = box.Bounds();
  opening.box = scene::Aabb3{{Round4(plan.min.x), Round4(bottom), Round4(plan.min.z)},
                             {Round4(plan.max.x), Round4(top), Round4(plan.max.z)}};
  room_.openings.push_back(opening);
  opening_boxes_.push_back(box);
  opening_wall_.push_back(wall);
  if (door) {
    door_zones_.push_back(BoxAlongWall(w, offset, width, width / 2, width));
  } else {
    window_zones_.push_back(BoxAlongWall(w, offset, width, kWindowZoneDepth / 2, kWindowZoneDepth));
    window_mid_.push_back((bottom + top) / 2);
  }
  return true;
}

bool RoomBuilder::Compatible(const Placed& p, const Placed& q, bool same_group) const {
  if (p.tier == Tier::kFloor && q.tier == Tier::kFloor) {
    const double clearance = same_group ? kMemberClearance : kGroupClearance;
    if (!geometry::Overlaps(p.box, q.box, clearance)) return true;
    return same_group && ((p.seat && q.table) || (p.table && q.seat));
  }
  if (p.tier == Tier::kRug && q.tier == Tier::kRug) return !geometry::Overlaps(p.box, q.box);
  if (p.tier == Tier::kSurface && q.tier == Tier::kSurface) {
    return !geometry::Overlaps(p.box, q.box, kMemberClearance);
  }
  if (p.tier == Tier::kWall && q.tier == Tier::kWall)
    return !geometry::Overlaps(p.box, q.box, 0.05);
  const Placed* wall = p.tier == Tier::kWall ? &p : q.tier == Tier::kWall ? &q : nullptr;
  const Placed* other = wall == &p ? &q : &p;
  if (wall != nullptr && (other->tier == Tier::kFloor || other->tier == Tier::kSurface)) {
    // A picture hangs above lower furniture, never behind taller pieces.
    return other->top < wall->bottom - 0.02 || !geometry::Overlaps(wall->box, other->box, 0.02);
  }
  return true;
}

bool RoomBuilder::Acceptable(const Placed& p, const std::vector<Placed>& group_members) const {
  if (p.tier == Tier::kFloor || p.tier == Tier::kRug) {
    for (const Obb& zone : door_zones_) {
      if (geometry::Overlaps(p.box, zone)) return false;
    }
  }
  if (p.tier == Tier::kFloor) {
    for (size_t k = 0; k < window_zones_.size(); ++k) {
      if (p.top > window_mid_[k] && geometry::Overlaps(p.box, window_zones_[k])) return false;
    }
  }
  if (p.tier == Tier::kWall) {
    for (const Obb& box : opening_boxes_) {
      if (geometry::Overlaps(p.box, box, 0.1)) return false;
    }
  }
  for (const Placed& q : placed_) {
    if (!Compatible(p, q, false)) return false;
  }
  for (const Placed& q : group_members) {
    if (!Compatible(p, q, true)) return false;
  }
  return true;
}

bool RoomBuilder::PlaceGroup(const GroupPlan& plan, base::Rng& rng, int attempts) {
  const size_t n = plan.members.size();
  // The group's nominal extent in its frame (floor and rug members).
  double xmin = 1e9, xmax = -1e9, zmin = 1e9;
  for (const Member& m : plan.members) {
    if (m.support >= 0 || m.model->tier == Tier::kWall) continue;
    const geometry::Aabb2 b = scene::Footprint(m.model->bbox, {1, 1, 1}, m.pose).Bounds();
    xmin = std::min(xmin, b.min.x);
    xmax = std::max(xmax, b.max.x);
    zmin = std::min(zmin, b.min.z);
  }
  if (xmin > xmax) {  // wall-only group: its span is the members' width
    for (const Member& m : plan.members) {
      xmin = std::min(xmin, m.pose.x + m.model->bbox.min.x);
      xmax = std::max(xmax, m.pose.x + m.model->bbox.max.x);
    }
    zmin = 0;
  }
  const double width = xmax - xmin;
  double total = 0;
  for (const Wall& w : walls_) {
    if (w.length >= width + 0.04) total += w.length;
  }
  if (total <= 0) return false;

  std::vector<Transform> poses(n), world(n);
  std::vector<Placed> candidate;
  candidate.reserve(n);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const bool noisy = attempt < attempts * 2 / 3;  // last tries use the designer's exact rule
    for (size_t i = 0; i < n; ++i) {
      const Member& m = plan.members[i];
      poses[i] = m.pose;
      if (i == 0 || !noisy) continue;
      if (m.support >= 0) {
        poses[i].x += Noise(rng, kSurfaceSigma, 2 * kSurfaceSigma);
        poses[i].z += Noise(rng, kSurfaceSigma, 2 * kSurfaceSigma);
        poses[i].theta += Noise(rng, kAngleSigma, kAngleClamp);
        continue;
      }
      poses[i].x += Noise(rng, kPosSigma, kPosClamp);
      if (m.model->tier == Tier::kWall) continue;
      poses[i].z += Noise(rng, kPosSigma, kPosClamp);
      poses[i].theta += Noise(rng, kAngleSigma, kAngleClamp);
      if (m.model->tier == Tier::kFloor && rng.Uniform() < kOutlierRate) {
        const double sign = rng.Uniform() < 0.5 ? -1.0 : 1.0;
        if (rng.Uniform() < 0.5) {
          poses[i].x += sign * rng.Uniform(0.3, 0.6);
        } else {
          poses[i].theta += sign * geometry::kPi / 2;
        }
      }
    }
    // Pick a wall (by length), a lift off it and a position along it (a third at a corner).
    double r = rng.Uniform() * total;
    size_t wi = 0;
    for (; wi < walls_.size(); ++wi) {
      if (walls_[wi].length < width + 0.04) continue;
      r -= walls_[wi].length;
      if (r < 0) break;
    }
    if (wi == walls_.size()) wi = walls_.size() - 1;
    while (walls_[wi].length < width + 0.04) wi = (wi + 1) % walls_.size();
    const Wall& w = walls_[wi];
    const double lift = rng.Uniform(plan.lift_min, plan.lift_max);
    const double lo = -xmin + 0.01, hi = w.length - xmax - 0.01;
    const double u = rng.Uniform();
    const double t = u < 1.0 / 6 ? lo : u < 1.0 / 3 ? hi : rng.Uniform(lo, hi);
    const Vec2 origin = w.a + w.dir * t + w.normal * (lift - zmin);
    const Transform group{origin.x, 0, origin.z, w.theta};

    candidate.clear();
    bool ok = true;
    for (size_t i = 0; i < n && ok; ++i) {
      const Member& m = plan.members[i];
      Transform local = poses[i];
      if (m.support >= 0) {
        Transform on = local;
        on.y = 0;
        world[i] = scene::Compose(world[m.support], on);
        world[i].y = world[m.support].y + plan.members[m.support].model->bbox.max.y;
      } else {
        if (m.model->tier == Tier::kWall) {
          local.z = zmin - lift - m.model->bbox.min.z + kWallObjectGap;
        } else {
          local.y = 0;
        }
        world[i] = scene::Compose(group, local);
      }
      world[i] = RoundPose(world[i]);
      Placed p;
      p.box = scene::Footprint(m.model->bbox, {1, 1, 1}, world[i]);
      p.tier = m.model->tier;
      p.bottom = world[i].y + m.model->bbox.min.y;
      p.top = world[i].y + m.model->bbox.max.y;
      p.group = groups_;
      p.seat = IsSeat(*m.model);
      p.table = IsTableLike(*m.model);
      if (m.support >= 0) {
        const auto corners = candidate[m.support].box.Corners();
        ok = geometry::Contains(geometry::Polygon({corners.begin(), corners.end()}), p.box);
      } else {
        ok = geometry::Contains(room_.shape, p.box);
      }
      ok = ok && Acceptable(p, candidate);
      candidate.push_back(p);
    }
    if (!ok) continue;
    for (size_t i = 0; i < n; ++i) {
      scene::Object object;
      object.id = absl::StrCat(room_.id, "_", room_.objects.size());
      object.model_id = plan.members[i].model->id;
      object.transform = world[i];
      object.local_bbox = plan.members[i].model->bbox;
      room_.objects.push_back(std::move(object));
      placed_.push_back(candidate[i]);
    }
    ++groups_;
    return true;
  }
  return false;
}

scene::Room RoomBuilder::Finish() && { return std::move(room_); }

}  // namespace hl::corpus::internal
