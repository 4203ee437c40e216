#include "core/layout/arranging.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/layout/openings.h"

namespace hl::layout {
namespace {

using geometry::Aabb2;
using geometry::Obb;
using geometry::Vec2;

struct Wall {
  Vec2 a;  // start
  Vec2 d;  // unit direction
  Vec2 n;  // unit inward normal
  double length = 0;
  double facing = 0;  // theta that turns +Z onto n
};

// A candidate: which wall, where along it, how far in and turned by how much.
struct Candidate {
  int wall = 0;
  enum Kind : uint8_t { kCentre, kStartFlush, kEndFlush } kind = kCentre;
  double along = 0;  // kCentre: footprint centre; kStartFlush: its start; kEndFlush: its end [m]
};

struct Placed {
  Obb box;
  Aabb2 bounds;
  double height = 0;
  bool floor_layer = true;
  int wall = -1;
  bool has_rug = false;
  Obb rug;
  Aabb2 rug_bounds;
};

struct Block {
  Obb box;
  Aabb2 bounds;
  bool window = false;
  double mid_height = 0;
};

Obb ToWorld(const Aabb2& local, const scene::Transform& pose) {
  const Vec2 c = geometry::Rotate(local.Center(), pose.theta) + Vec2{pose.x, pose.z};
  return Obb{c, {local.Width() / 2, local.Depth() / 2}, pose.theta};
}

// Projection range of `local` rotated by theta onto axis `axis`.
void Project(const Aabb2& local, double theta, Vec2 axis, double& lo, double& hi) {
  lo = 1e300;
  hi = -1e300;
  const Vec2 corners[4] = {
      local.min, {local.max.x, local.min.z}, local.max, {local.min.x, local.max.z}};
  const double cos_theta = std::cos(theta), sin_theta = std::sin(theta);
  for (const Vec2& c : corners) {
    const double t = geometry::Dot(geometry::Rotate(c, cos_theta, sin_theta), axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
}

class Arranger {
 public:
  Arranger(const scene::Room& room, const LayoutOptions& options, base::Rng& rng)
      : room_(room), options_(options), rng_(rng) {
    const auto& shape = room.shape;
    walls_.reserve(shape.size());
    for (size_t i = 0; i < shape.size(); ++i) {
      Wall w;
      w.a = shape.EdgeStart(i);
      const Vec2 b = shape.EdgeEnd(i);
      w.length = geometry::Length(b - w.a);
      w.d = (b - w.a) * (1.0 / w.length);
      w.n = shape.InwardNormal(i);
      w.facing = std::atan2(w.n.x, w.n.z);
      walls_.push_back(w);
    }
    for (const OpeningBlock& ob :
         MakeOpeningBlocks(room, options.door_clearance_m, options.window_clearance_m)) {
      Block b;
      b.box = ob.box;
      b.bounds = ob.box.Bounds();
      b.window = ob.kind == scene::OpeningKind::kWindow;
      b.mid_height = (ob.bottom + ob.top) / 2;
      blocks_.push_back(b);
      openings_.push_back(ob);
    }
    candidates_.reserve(1024);
  }

  std::optional<PlacedGroup> PlaceGroup(const GroupShape& g, int64_t& tried) {
    // Heuristic poses: both corners of each wall, then flush beside each placed group along its
    // wall.
    candidates_.clear();
    for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
      candidates_.push_back({w, Candidate::kStartFlush, 0.0});
      candidates_.push_back({w, Candidate::kEndFlush, walls_[w].length});
    }
    for (const Placed& p : placed_) {
      if (p.wall < 0 || p.floor_layer != g.floor_layer) continue;
      const Wall& w = walls_[p.wall];
      double lo, hi;
      ProjectObb(p.box, w, lo, hi);
      candidates_.push_back({p.wall, Candidate::kStartFlush, hi + options_.group_gap_m * 1.5});
      candidates_.push_back({p.wall, Candidate::kEndFlush, lo - options_.group_gap_m * 1.5});
    }
    rng_.Shuffle(candidates_);
    if (auto pose = TryAll(g, tried)) return pose;
    // Random poses along the walls, 2^n per metre.
    for (int level = 0; level <= options_.max_density_level; ++level) {
      candidates_.clear();
      const double per_metre = std::ldexp(1.0, level);
      for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
        const int count = std::max(1, static_cast<int>(std::ceil(per_metre * walls_[w].length)));
        for (int k = 0; k < count; ++k) {
          candidates_.push_back({w, Candidate::kCentre, rng_.Uniform() * walls_[w].length});
        }
      }
      rng_.Shuffle(candidates_);
      if (auto pose = TryAll(g, tried)) return pose;
    }
    return std::nullopt;
  }

  std::optional<scene::Transform> PlaceWallObject(const WallObjectShape& s, int64_t& tried) {
    for (int level = 0; level <= options_.max_density_level; ++level) {
      candidates_.clear();
      const double per_metre = std::ldexp(1.0, level);
      for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
        if (walls_[w].length < s.width) continue;
        const int count = std::max(1, static_cast<int>(std::ceil(per_metre * walls_[w].length)));
        for (int k = 0; k < count; ++k) {
          candidates_.push_back(
              {w, Candidate::kCentre, s.width / 2 + rng_.Uniform() * (walls_[w].length - s.width)});
        }
      }
      rng_.Shuffle(candidates_);
      for (const Candidate& c : candidates_) {
        ++tried;
        if (auto pose = TryWallObject(s, c)) return pose;
      }
    }
    return std::nullopt;
  }

  void AddPlaced(const PlacedGroup& p, const GroupShape& g) {
    Placed placed{p.footprint, p.footprint.Bounds(), g.height, g.floor_layer, p.wall};
    if (g.has_rug) {
      placed.has_rug = true;
      placed.rug = ToWorld(g.rug, p.pose);
      placed.rug_bounds = placed.rug.Bounds();
    }
    placed_.push_back(placed);
  }

 private:
  void ProjectObb(const Obb& box, const Wall& w, double& lo, double& hi) const {
    lo = 1e300;
    hi = -1e300;
    for (const Vec2& c : box.Corners()) {
      const double t = geometry::Dot(c - w.a, w.d);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }

  std::optional<PlacedGroup> TryAll(const GroupShape& g, int64_t& tried) {
    for (const Candidate& c : candidates_) {
      ++tried;
      if (auto pose = TryGroup(g, c)) return pose;
    }
    return std::nullopt;
  }

  std::optional<PlacedGroup> TryGroup(const GroupShape& g, const Candidate& c) {
    const Wall& w = walls_[c.wall];
    double lifting = 0, offset = 0;
    if (g.wall != nullptr && !g.wall->samples.empty()) {
      const priors::WallSample& s = g.wall->samples[rng_.Below(g.wall->samples.size())];
      lifting = std::max(0.0, s.distance);
      offset = s.orientation;
    }
    const double theta = geometry::WrapAngle(w.facing + offset);
    // Extent's projection on the wall direction and on the inward normal, relative to the origin.
    double lo_d, hi_d, lo_n, hi_n;
    Project(g.extent, theta, w.d, lo_d, hi_d);
    Project(g.extent, theta, w.n, lo_n, hi_n);
    double u = 0;  // origin's position along the wall
    switch (c.kind) {
      case Candidate::kCentre:
        u = c.along - (lo_d + hi_d) / 2;
        break;
      case Candidate::kStartFlush:
        u = c.along - lo_d + 1e-6;
        break;
      case Candidate::kEndFlush:
        u = c.along - hi_d - 1e-6;
        break;
    }
    const double v =
        lifting + options_.wall_gap_m - lo_n + 1e-6;  // origin's distance from the wall
    const Vec2 origin = w.a + w.d * u + w.n * v;
    PlacedGroup result;
    result.pose = {origin.x, 0, origin.z, theta};
    result.footprint = ToWorld(g.footprint, result.pose);
    result.wall = c.wall;
    const Aabb2 fb = result.footprint.Bounds();
    // Cheap rejections first: placed groups and blocks by AABB, then SAT, then the polygon.
    for (const Placed& p : placed_) {
      if (p.floor_layer != g.floor_layer) continue;
      if (!geometry::Overlaps(fb, p.bounds, options_.group_gap_m)) continue;
      if (geometry::Overlaps(result.footprint, p.box, options_.group_gap_m)) return std::nullopt;
    }
    if (g.has_rug) {
      const Obb rug = ToWorld(g.rug, result.pose);
      const Aabb2 rb = rug.Bounds();
      for (const Placed& p : placed_) {
        if (!p.has_rug || !geometry::Overlaps(rb, p.rug_bounds)) continue;
        if (geometry::Overlaps(rug, p.rug)) return std::nullopt;
      }
    }
    if (g.floor_layer) {
      for (const Block& b : blocks_) {
        if (b.window && g.height <= b.mid_height) continue;
        if (!geometry::Overlaps(fb, b.bounds)) continue;
        if (geometry::Overlaps(result.footprint, b.box)) return std::nullopt;
      }
    }
    const Obb extent = ToWorld(g.extent, result.pose);
    if (!geometry::Contains(room_.shape, extent)) return std::nullopt;
    return result;
  }

  std::optional<scene::Transform> TryWallObject(const WallObjectShape& s, const Candidate& c) {
    const Wall& w = walls_[c.wall];
    const double lo = c.along - s.width / 2, hi = c.along + s.width / 2;
    for (const OpeningBlock& ob : openings_) {
      if (ob.wall == c.wall && lo < ob.along_hi && hi > ob.along_lo) return std::nullopt;
    }
    const Vec2 centre = w.a + w.d * c.along + w.n * (s.depth / 2 + 1e-6);
    const Obb box{centre, {s.width / 2, s.depth / 2}, w.facing};
    const Aabb2 bb = box.Bounds();
    for (const Placed& p : placed_) {
      if (!p.floor_layer || p.height <= s.bottom) continue;
      if (!geometry::Overlaps(bb, p.bounds)) continue;
      if (geometry::Overlaps(box, p.box)) return std::nullopt;
    }
    for (size_t k = 0; k < hung_.size(); ++k) {
      if (hung_shapes_[k].top <= s.bottom || hung_shapes_[k].bottom >= s.top) continue;
      if (geometry::Overlaps(box, hung_[k], 0.02)) return std::nullopt;
    }
    if (!geometry::Contains(room_.shape, box)) return std::nullopt;
    hung_.push_back(box);
    hung_shapes_.push_back(s);
    return scene::Transform{centre.x, s.bottom, centre.z, w.facing};
  }

  const scene::Room& room_;
  const LayoutOptions& options_;
  base::Rng& rng_;
  std::vector<Wall> walls_;
  std::vector<Block> blocks_;
  std::vector<OpeningBlock> openings_;
  std::vector<Placed> placed_;
  std::vector<Obb> hung_;
  std::vector<WallObjectShape> hung_shapes_;
  std::vector<Candidate> candidates_;
};

}  // namespace

ArrangeResult ArrangeGroups(const scene::Room& room, absl::Span<GroupShape> groups,
                            absl::Span<const WallObjectShape> wall_objects,
                            const LayoutOptions& options, base::Rng& rng,
                            const Resampler& resample) {
  ArrangeResult result;
  result.groups.resize(groups.size());
  result.wall_objects.resize(wall_objects.size());
  Arranger arranger(room, options, rng);
  // Largest footprint first (paper 5.2); ties keep input order.
  std::vector<int> order(groups.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return groups[a].footprint.Area() > groups[b].footprint.Area();
  });
  for (int i : order) {
    for (int attempt = 0;; ++attempt) {
      if (auto placed = arranger.PlaceGroup(groups[i], result.poses_tried)) {
        arranger.AddPlaced(*placed, groups[i]);
        result.groups[i] = *placed;
        break;
      }
      if (attempt >= options.max_resamples || !resample || !resample(i, groups[i])) break;
    }
  }
  for (size_t i = 0; i < wall_objects.size(); ++i) {
    result.wall_objects[i] = arranger.PlaceWallObject(wall_objects[i], result.poses_tried);
  }
  return result;
}

}  // namespace hl::layout
