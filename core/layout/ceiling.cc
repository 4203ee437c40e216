#include "core/layout/ceiling.h"

#include <algorithm>
#include <cmath>

namespace hl::layout {
namespace {

constexpr double kGridStep = 0.25;     // [m]
constexpr int kMaxGridSide = 48;       // grid points per side at most (a 12 m room at 0.25 m)
constexpr double kClearance = 0.05;    // [m] kept between a hung object and what reaches its height
constexpr double kHeightSlack = 0.02;  // [m] vertical overlap tolerated

// Area centroid of a simple polygon; the vertex mean for a degenerate one.
geometry::Vec2 Centroid(const geometry::Polygon& polygon) {
  const std::vector<geometry::Vec2>& v = polygon.vertices();
  double twice = 0, cx = 0, cz = 0;
  for (size_t i = 0, n = v.size(); i < n; ++i) {
    const geometry::Vec2 a = v[i], b = v[(i + 1) % n];
    const double c = geometry::Cross(a, b);
    twice += c;
    cx += (a.x + b.x) * c;
    cz += (a.z + b.z) * c;
  }
  if (std::abs(twice) < 1e-12) {
    geometry::Vec2 mean{0, 0};
    for (const geometry::Vec2& p : v) mean = mean + p;
    return {mean.x / static_cast<double>(v.size()), mean.z / static_cast<double>(v.size())};
  }
  return {cx / (3 * twice), cz / (3 * twice)};
}

bool Meets(const PlacedExtent& a, const PlacedExtent& b) {
  if (std::min(a.top, b.top) - std::max(a.bottom, b.bottom) <= kHeightSlack) return false;
  return geometry::Overlaps(a.footprint, b.footprint, kClearance);
}

// The extent of `object` hung at `theta` with its footprint centred on `centre`, and its pose.
struct Hung {
  scene::Transform pose;
  PlacedExtent extent;
};
Hung HangAt(const CeilingObject& object, double bottom, geometry::Vec2 centre, double theta) {
  Hung h;
  h.pose = scene::PoseForFootprint(*object.bbox, object.scale, centre, bottom, theta);
  h.extent.footprint = scene::Footprint(*object.bbox, object.scale, h.pose);
  h.extent.bottom = bottom;
  h.extent.top = bottom + object.bbox->Size().y * object.scale.y;
  return h;
}

}  // namespace

std::vector<std::optional<scene::Transform>> PlaceCeilingObjects(
    const scene::Room& room, const std::vector<CeilingObject>& objects,
    const std::vector<PlacedExtent>& standing, const std::vector<geometry::Vec2>& anchors) {
  std::vector<std::optional<scene::Transform>> out(objects.size());
  std::vector<PlacedExtent> hung;
  const geometry::Vec2 centre = Centroid(room.shape);
  // Candidate centres, in order of preference; the grid is built only when needed.
  std::vector<geometry::Vec2> candidates{centre};
  candidates.insert(candidates.end(), anchors.begin(), anchors.end());
  bool grid_added = false;
  auto add_grid = [&] {
    grid_added = true;
    const geometry::Aabb2 b = room.shape.Bounds();
    const int nx = std::clamp(static_cast<int>(b.Width() / kGridStep), 1, kMaxGridSide);
    const int nz = std::clamp(static_cast<int>(b.Depth() / kGridStep), 1, kMaxGridSide);
    std::vector<geometry::Vec2> grid;
    for (int i = 0; i <= nx; ++i) {
      for (int j = 0; j <= nz; ++j)
        grid.push_back({b.min.x + b.Width() * i / nx, b.min.z + b.Depth() * j / nz});
    }
    std::stable_sort(grid.begin(), grid.end(), [&](geometry::Vec2 p, geometry::Vec2 q) {
      return geometry::Distance(p, centre) < geometry::Distance(q, centre);
    });
    candidates.insert(candidates.end(), grid.begin(), grid.end());
  };
  // Footprint extents (axis-aligned) and heights of objects that found no spot: one at least as
  // wide, deep and tall finds none either (what is hung only grows), so a room of thousands of
  // equal lamps costs one search, not thousands.
  struct Failed {
    double wx, wz, height;
  };
  std::vector<Failed> failed;
  for (size_t k = 0; k < objects.size(); ++k) {
    const CeilingObject& o = objects[k];
    const double height = o.bbox->Size().y * o.scale.y;
    if (o.given.y > 1e-6) {
      const geometry::Obb given = scene::Footprint(*o.bbox, o.scale, o.given);
      if (geometry::Contains(room.shape, given, 0.02)) {
        out[k] = o.given;
        const double bottom = o.given.y + o.bbox->min.y * o.scale.y;
        hung.push_back({given, bottom, bottom + height});
        continue;
      }
    }
    const double bottom = std::max(0.0, room.height - height);
    const geometry::Aabb2 extent =
        HangAt(o, bottom, {0, 0}, o.given.theta).extent.footprint.Bounds();
    const Failed self{extent.Width(), extent.Depth(), height};
    const bool hopeless = std::any_of(failed.begin(), failed.end(), [&](const Failed& f) {
      return self.wx >= f.wx && self.wz >= f.wz && self.height >= f.height;
    });
    if (hopeless) continue;
    auto fits = [&](const Hung& h) {
      if (!geometry::Contains(room.shape, h.extent.footprint, 1e-6)) return false;
      for (const PlacedExtent& s : standing) {
        if (Meets(h.extent, s)) return false;
      }
      for (const PlacedExtent& s : hung) {
        if (Meets(h.extent, s)) return false;
      }
      return true;
    };
    for (size_t c = 0; !out[k]; ++c) {
      if (c == candidates.size()) {
        if (grid_added) break;
        add_grid();
      }
      const Hung h = HangAt(o, bottom, candidates[c], o.given.theta);
      if (!fits(h)) continue;
      out[k] = h.pose;
      hung.push_back(h.extent);
    }
    if (!out[k]) failed.push_back(self);
  }
  return out;
}

}  // namespace hl::layout
