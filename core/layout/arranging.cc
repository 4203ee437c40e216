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

// A stretch of a wall, [lo, hi] metres from its start, where a group of `width` may stand.
struct Span {
  int wall = 0;
  double lo = 0, hi = 0;
  double width = 0;
};

struct PlacedBox {
  Obb box;
  Aabb2 bounds;
  double top = 0;
  geometry::ObbAxes axes;  // box.Axes()
};

// A placed group as the heuristic poses see it: its extent along its wall.
struct PlacedOnWall {
  int wall = -1;
  double lo = 0, hi = 0;  // [m] from the wall's start
  bool floor_layer = true;
  double depth = 0;  // [m] how far its floor boxes reach into the room from the wall
  int follows = -1;  // GroupShape::follows
};

// A hung wall object: its wall, its centre along it and its extent.
struct HungOnWall {
  int wall = -1;
  double along = 0, width = 0, depth = 0;  // [m]
  int follows = -1;                        // WallObjectShape::follows
};

constexpr double kRunGap = 0.03;      // [m] between hung cabinets of a run
constexpr int kMaxRunSteps = 64;      // pieces of a run a new piece is tried beside, at most
constexpr double kCornerReach = 0.1;  // [m] a piece this close to a wall's end stands in its corner
// Random poses made at one density level of a floor group's placement, and tried for one wall
// object over all levels, at most: 2^level poses per metre of wall stay countable in any room
// (a room of realistic size never reaches these, so its poses are as without them).
constexpr int64_t kMaxRandomPosesMade = 65536;

// Poses per span for `wanted` poses each (0: none): all of them when their sum is within
// `budget`, else shares of `budget` in proportion (at least one each while the budget lasts).
std::vector<int64_t> Apportion(const std::vector<double>& wanted, int64_t budget) {
  double total = 0;
  for (double w : wanted) total += w;
  std::vector<int64_t> out(wanted.size(), 0);
  const double scale =
      total <= static_cast<double>(budget) ? 1.0 : static_cast<double>(budget) / total;
  int64_t left = budget;
  for (size_t i = 0; i < wanted.size() && left > 0; ++i) {
    if (wanted[i] <= 0) continue;
    const double share = std::min(std::ceil(wanted[i] * scale), static_cast<double>(left));
    out[i] = std::max<int64_t>(1, static_cast<int64_t>(share));
    left -= out[i];
  }
  return out;
}

struct Block {
  Obb box;
  Aabb2 bounds;
  bool window = false;
  double mid_height = 0;
  geometry::ObbAxes axes;  // box.Axes()
};

Aabb2 Merge(const Aabb2& a, const Aabb2& b) {
  return {{std::min(a.min.x, b.min.x), std::min(a.min.z, b.min.z)},
          {std::max(a.max.x, b.max.x), std::max(a.max.z, b.max.z)}};
}

// Projection range of `box` on the unit axis `axis`.
void ProjectObb(const Obb& box, const geometry::ObbAxes& box_axes, Vec2 axis, double& lo,
                double& hi) {
  const double c = geometry::Dot(box.center, axis);
  const double r = box.half.x * std::abs(geometry::Dot(box_axes[0], axis)) +
                   box.half.z * std::abs(geometry::Dot(box_axes[1], axis));
  lo = c - r;
  hi = c + r;
}
void ProjectObb(const Obb& box, Vec2 axis, double& lo, double& hi) {
  ProjectObb(box, box.Axes(), axis, lo, hi);
}

// `local` (group frame) turned by theta (cos_t, sin_t given) about the group origin.
Obb Turned(const Obb& local, double theta, double cos_t, double sin_t) {
  return Obb{geometry::Rotate(local.center, cos_t, sin_t), local.half,
             geometry::WrapAngle(local.theta + theta)};
}

class Arranger {
 public:
  Arranger(const scene::Room& room, const LayoutOptions& options, base::Rng& rng)
      : room_(room),
        options_(options),
        rng_(rng),
        clearance_(options.group_gap_m),
        random_cap_(options.max_random_poses) {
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
      b.axes = ob.box.Axes();
      b.bounds = ob.box.Bounds(b.axes);
      b.window = ob.kind == scene::OpeningKind::kWindow;
      b.mid_height = (ob.bottom + ob.top) / 2;
      blocks_.push_back(b);
      openings_.push_back(ob);
    }
    for (size_t i = 0; i < shape.size(); ++i) {
      const Vec2 prev = shape.EdgeStart((i + shape.size() - 1) % shape.size());
      const Vec2 v = shape.EdgeStart(i), next = shape.EdgeEnd(i);
      if (geometry::Cross(v - prev, next - v) < -1e-9) reflex_.push_back(v);  // a right turn
    }
    candidates_.reserve(1024);
  }

  // Whether the room's poses (options_.max_poses_per_room) are spent: nothing more is placed.
  bool Spent(int64_t tried) const { return tried >= options_.max_poses_per_room; }

  // `keep_passage`: try first with options_.passage_m between groups (a group's first attempt).
  std::optional<PlacedGroup> PlaceGroup(const GroupShape& g, bool keep_passage, int64_t& tried) {
    if ((g.boxes.empty() && g.rugs.empty()) || Spent(tried)) return std::nullopt;
    // A run goes on beside one of its pieces, the latest first: along that piece's wall either
    // way, then round the corner at the wall's end or start (clear of the piece's depth).
    candidates_.clear();
    const int n = static_cast<int>(walls_.size());
    const double run_gap = options_.group_gap_m * 1.5;
    for (int f = g.follows, steps = 0; f >= 0 && static_cast<size_t>(f) < placed_by_group_.size() &&
                                       placed_by_group_[f] && steps < kMaxRunSteps;
         f = placed_by_group_[f]->follows, ++steps) {
      const PlacedOnWall& p = *placed_by_group_[f];
      if (p.wall < 0) continue;
      const int next = (p.wall + 1) % n, prev = (p.wall + n - 1) % n;
      candidates_.push_back({p.wall, Candidate::kStartFlush, p.hi + run_gap});
      candidates_.push_back({p.wall, Candidate::kEndFlush, p.lo - run_gap});
      // Round the corner only from a piece that stands in it.
      if (p.hi >= walls_[p.wall].length - kCornerReach)
        candidates_.push_back({next, Candidate::kStartFlush, p.depth + run_gap});
      if (p.lo <= kCornerReach)
        candidates_.push_back(
            {prev, Candidate::kEndFlush, walls_[prev].length - p.depth - run_gap});
    }
    if (auto pose = TryAll(g, tried)) return pose;
    // First keeping a passage to the other groups, then as close as group_gap_m.
    if (Spent(tried)) return std::nullopt;
    if (keep_passage && options_.passage_m > options_.group_gap_m) {
      clearance_ = options_.passage_m;
      random_cap_ = std::min(options_.max_random_poses, options_.max_passage_random_poses);
      std::optional<PlacedGroup> pose = PlaceFromSpans(g, tried);
      clearance_ = options_.group_gap_m;
      random_cap_ = options_.max_random_poses;
      if (pose || Spent(tried)) return pose;
    }
    return PlaceFromSpans(g, tried);
  }

  // The free-span search of PlaceGroup at the current clearance_ between groups.
  std::optional<PlacedGroup> PlaceFromSpans(const GroupShape& g, int64_t& tried) {
    const bool has_priors = g.wall != nullptr && !g.wall->samples.empty();
    double max_lift = 0;
    if (has_priors) {
      for (const priors::WallSample& s : g.wall->samples)
        max_lift = std::max(max_lift, std::min(1.0, std::max(0.0, s.distance)));
    }
    // The free spans of every wall for this group, at its orientation without offset.
    spans_.clear();
    for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
      const Wall& wall = walls_[w];
      const double theta = geometry::WrapAngle(wall.facing + (has_priors ? 0.0 : g.turn));
      double lo_d, hi_d, lo_n, hi_n;
      ProjectTurned(g, theta, wall.d, lo_d, hi_d);
      ProjectTurned(g, theta, wall.n, lo_n, hi_n);
      const double width = hi_d - lo_d;
      const double depth = hi_n - lo_n + max_lift + options_.wall_gap_m;
      AddFreeSpans(g, w, width, depth);
    }
    // Both ends of each span: corners and flush beside placed groups and openings.
    candidates_.clear();
    for (const Span& s : spans_) {
      candidates_.push_back({s.wall, Candidate::kStartFlush, s.lo});
      candidates_.push_back({s.wall, Candidate::kEndFlush, s.hi});
    }
    rng_.Shuffle(candidates_);
    if (g.starts_run) {
      // A run's first piece: the ends in a corner first, so the run can turn it.
      std::stable_partition(candidates_.begin(), candidates_.end(), [&](const Candidate& c) {
        return c.kind == Candidate::kStartFlush ? c.along <= 1e-6
                                                : c.along >= walls_[c.wall].length - 1e-6;
      });
    }
    if (auto pose = TryAll(g, tried)) return pose;
    // Random poses inside the spans with slack, 2^n per metre of slack.
    int64_t random_tried = 0;
    for (int level = 0; level <= options_.max_density_level && !Spent(tried); ++level) {
      candidates_.clear();
      const double per_metre = std::ldexp(1.0, level);
      std::vector<double> wanted;
      for (const Span& s : spans_) {
        const double slack = s.hi - s.lo - s.width;
        wanted.push_back(slack <= 1e-3 ? 0.0 : std::max(1.0, std::ceil(per_metre * slack)));
      }
      const std::vector<int64_t> counts = Apportion(wanted, kMaxRandomPosesMade);
      for (size_t i = 0; i < spans_.size(); ++i) {
        const Span& s = spans_[i];
        const double slack = s.hi - s.lo - s.width;
        for (int64_t k = 0; wanted[i] > 0 && k < counts[i]; ++k) {
          candidates_.push_back({s.wall, Candidate::kStartFlush, s.lo + rng_.Uniform() * slack});
        }
      }
      if (candidates_.empty() || random_tried >= random_cap_) break;
      rng_.Shuffle(candidates_);
      if (static_cast<int64_t>(candidates_.size()) > random_cap_ - random_tried) {
        candidates_.resize(random_cap_ - random_tried);
      }
      random_tried += static_cast<int64_t>(candidates_.size());
      if (auto pose = TryAll(g, tried)) return pose;
    }
    // The corners of each wall and flush beside each placed group: a union footprint may fit
    // where its bounding band does not (a notch, a reflex corner).
    if (Spent(tried)) return std::nullopt;
    candidates_.clear();
    for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
      candidates_.push_back({w, Candidate::kStartFlush, 0.0});
      candidates_.push_back({w, Candidate::kEndFlush, walls_[w].length});
    }
    for (const PlacedOnWall& p : placed_groups_) {
      if (p.wall < 0 || p.floor_layer != g.floor_layer()) continue;
      candidates_.push_back({p.wall, Candidate::kStartFlush, p.hi + clearance_ * 1.5});
      candidates_.push_back({p.wall, Candidate::kEndFlush, p.lo - clearance_ * 1.5});
    }
    rng_.Shuffle(candidates_);
    return TryAll(g, tried);
  }

  std::optional<scene::Transform> PlaceWallObject(const WallObjectShape& s, int index,
                                                  int64_t& tried) {
    if (hung_by_index_.size() <= static_cast<size_t>(index)) hung_by_index_.resize(index + 1);
    if (Spent(tried)) return std::nullopt;
    // A run of hung cabinets: beside one of its pieces, the latest first, or round the corner
    // (see PlaceGroup).
    candidates_.clear();
    const int n = static_cast<int>(walls_.size());
    const double half = s.width / 2;
    for (int f = s.follows, steps = 0; f >= 0 && static_cast<size_t>(f) < hung_by_index_.size() &&
                                       hung_by_index_[f] && steps < kMaxRunSteps;
         f = hung_by_index_[f]->follows, ++steps) {
      const HungOnWall& p = *hung_by_index_[f];
      const int next = (p.wall + 1) % n, prev = (p.wall + n - 1) % n;
      candidates_.push_back({p.wall, Candidate::kCentre, p.along + p.width / 2 + kRunGap + half});
      candidates_.push_back({p.wall, Candidate::kCentre, p.along - p.width / 2 - kRunGap - half});
      if (p.along + p.width / 2 >= walls_[p.wall].length - kCornerReach)
        candidates_.push_back({next, Candidate::kCentre, p.depth + kRunGap + half});
      if (p.along - p.width / 2 <= kCornerReach)
        candidates_.push_back(
            {prev, Candidate::kCentre, walls_[prev].length - p.depth - kRunGap - half});
    }
    if (s.starts_run) {
      for (int w = 0; w < n; ++w) {
        candidates_.push_back({w, Candidate::kCentre, half});
        candidates_.push_back({w, Candidate::kCentre, walls_[w].length - half});
      }
      rng_.Shuffle(candidates_);
    }
    auto try_candidates = [&]() -> std::optional<scene::Transform> {
      for (const Candidate& c : candidates_) {
        if (Spent(tried)) return std::nullopt;
        ++tried;
        if (auto pose = TryWallObject(s, c)) {
          hung_by_index_[index] = HungOnWall{c.wall, c.along, s.width, s.depth, s.follows};
          return pose;
        }
      }
      return std::nullopt;
    };
    if (auto pose = try_candidates()) return pose;
    int64_t random_left = kMaxRandomPosesMade;
    for (int level = 0; level <= options_.max_density_level && random_left > 0; ++level) {
      candidates_.clear();
      const double per_metre = std::ldexp(1.0, level);
      std::vector<double> wanted;
      for (const Wall& wall : walls_) {
        wanted.push_back(wall.length < s.width ? 0.0
                                               : std::max(1.0, std::ceil(per_metre * wall.length)));
      }
      const std::vector<int64_t> counts = Apportion(wanted, random_left);
      for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
        for (int64_t k = 0; wanted[w] > 0 && k < counts[w]; ++k) {
          candidates_.push_back(
              {w, Candidate::kCentre, s.width / 2 + rng_.Uniform() * (walls_[w].length - s.width)});
        }
      }
      random_left -= static_cast<int64_t>(candidates_.size());
      rng_.Shuffle(candidates_);
      if (auto pose = try_candidates()) return pose;
    }
    return std::nullopt;
  }

  void AddPlaced(const PlacedGroup& p, const GroupShape& g, int index) {
    const double cos_t = std::cos(p.pose.theta), sin_t = std::sin(p.pose.theta);
    const Vec2 origin{p.pose.x, p.pose.z};
    PlacedOnWall on_wall{p.wall, 1e300, -1e300, g.floor_layer(), 0, g.follows};
    auto add = [&](const Obb& local, double top, std::vector<PlacedBox>& to) {
      Obb box = Turned(local, p.pose.theta, cos_t, sin_t);
      box.center = box.center + origin;
      const geometry::ObbAxes axes = box.Axes();
      to.push_back({box, box.Bounds(axes), top, axes});
      if (p.wall >= 0 && (g.floor_layer() ? &to == &floor_ : true)) {
        const Wall& w = walls_[p.wall];
        double lo, hi;
        ProjectObb(box, w.d, lo, hi);
        const double base = geometry::Dot(w.a, w.d);
        on_wall.lo = std::min(on_wall.lo, lo - base);
        on_wall.hi = std::max(on_wall.hi, hi - base);
        ProjectObb(box, w.n, lo, hi);
        on_wall.depth = std::max(on_wall.depth, hi - geometry::Dot(w.a, w.n));
      }
    };
    for (const MemberBox& b : g.boxes) add(b.box, b.top, floor_);
    for (const Obb& r : g.rugs) add(r, 0, rugs_);
    placed_groups_.push_back(on_wall);
    if (placed_by_group_.size() <= static_cast<size_t>(index)) placed_by_group_.resize(index + 1);
    placed_by_group_[index] = on_wall;
  }

 private:
  // Projection range, on `axis`, of the group's boxes and rugs turned by theta about its origin.
  void ProjectTurned(const GroupShape& g, double theta, Vec2 axis, double& lo, double& hi) const {
    const double cos_t = std::cos(theta), sin_t = std::sin(theta);
    lo = 1e300;
    hi = -1e300;
    auto take = [&](const Obb& local) {
      double l, h;
      ProjectObb(Turned(local, theta, cos_t, sin_t), axis, l, h);
      lo = std::min(lo, l);
      hi = std::max(hi, h);
    };
    for (const MemberBox& b : g.boxes) take(b.box);
    for (const Obb& r : g.rugs) take(r);
  }

  // Appends to spans_ the stretches of wall `w` at least `width` long along which a band `depth`
  // deep stays inside the room and clear of placed groups, door clearances and (for a group taller
  // than a window's mid-height) window blocks; a rug-only group: of placed rugs and doors. A
  // necessary condition for a bounding-band pose, not a sufficient one: candidates are still tested
  // exactly.
  void AddFreeSpans(const GroupShape& g, int w, double width, double depth) {
    const Wall& wall = walls_[w];
    if (wall.length < width - 1e-9) return;  // no span of it can be wide enough
    blocked_.clear();
    auto to_wall = [&](Vec2 p, double& u, double& v) {
      u = geometry::Dot(p - wall.a, wall.d);
      v = geometry::Dot(p - wall.a, wall.n);
    };
    // Room edges crossing the band (v in (eps, depth)).
    const double eps = 1e-6;
    const auto& shape = room_.shape;
    for (size_t e = 0; e < shape.size(); ++e) {
      if (static_cast<int>(e) == w) continue;
      double u0, v0, u1, v1;
      to_wall(shape.EdgeStart(e), u0, v0);
      to_wall(shape.EdgeEnd(e), u1, v1);
      if ((v0 <= eps && v1 <= eps) || (v0 >= depth && v1 >= depth)) continue;
      double t0 = 0, t1 = 1;
      if (v1 != v0) {
        const double ta = (eps - v0) / (v1 - v0), tb = (depth - v0) / (v1 - v0);
        t0 = std::max(0.0, std::min(ta, tb));
        t1 = std::min(1.0, std::max(ta, tb));
      }
      if (t0 > t1) continue;
      const double ua = u0 + (u1 - u0) * t0, ub = u0 + (u1 - u0) * t1;
      if (std::max(ua, ub) < 0 || std::min(ua, ub) > wall.length) continue;  // beyond the wall
      blocked_.push_back({std::min(ua, ub), std::max(ua, ub)});
    }
    auto block_box = [&](const Obb& box, double grow) {
      double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300;
      for (const Vec2& c : box.Corners()) {
        double u, v;
        to_wall(c, u, v);
        ulo = std::min(ulo, u);
        uhi = std::max(uhi, u);
        vlo = std::min(vlo, v);
        vhi = std::max(vhi, v);
      }
      if (vhi <= -grow || vlo >= depth + grow) return;
      if (uhi + grow < 0 || ulo - grow > wall.length) return;  // beyond the wall
      blocked_.push_back({ulo - grow, uhi + grow});
    };
    const double gap = clearance_ + 1e-4;
    if (g.floor_layer()) {
      for (const PlacedBox& p : floor_) block_box(p.box, gap);
      for (const Block& b : blocks_) {
        if (b.window && g.height <= b.mid_height) continue;
        block_box(b.box, 1e-4);
      }
    } else {
      for (const PlacedBox& p : rugs_) block_box(p.box, 1e-4);
      for (const Block& b : blocks_) {
        if (!b.window) block_box(b.box, 1e-4);
      }
    }
    std::sort(blocked_.begin(), blocked_.end());
    double cur = 0;
    auto free_span = [&](double lo, double hi) {
      lo = std::max(lo, 0.0);
      hi = std::min(hi, wall.length);
      if (hi - lo >= width - 1e-9) spans_.push_back({w, lo, hi, width});
    };
    for (const auto& [lo, hi] : blocked_) {
      if (lo > cur) free_span(cur, lo);
      cur = std::max(cur, hi);
      if (cur >= wall.length) break;
    }
    if (cur < wall.length) free_span(cur, wall.length);
  }

  std::optional<PlacedGroup> TryAll(const GroupShape& g, int64_t& tried) {
    for (const Candidate& c : candidates_) {
      if (Spent(tried)) return std::nullopt;
      ++tried;
      if (auto pose = TryGroup(g, c)) return pose;
    }
    return std::nullopt;
  }

  std::optional<PlacedGroup> TryGroup(const GroupShape& g, const Candidate& c) {
    const Wall& w = walls_[c.wall];
    double lifting = 0, offset = g.turn;
    if (g.wall != nullptr && !g.wall->samples.empty()) {
      const priors::WallSample& s = g.wall->samples[rng_.Below(g.wall->samples.size())];
      lifting = std::max(0.0, s.distance);
      offset = s.orientation;
    }
    const double theta = geometry::WrapAngle(w.facing + offset);
    const double cos_t = std::cos(theta), sin_t = std::sin(theta);
    // Members turned about the origin; their projections on the wall and its normal.
    world_.clear();
    world_rugs_.clear();
    world_axes_.clear();
    world_rug_axes_.clear();
    double lo_d = 1e300, hi_d = -1e300, lo_n = 1e300, hi_n = -1e300;
    auto take = [&](const Obb& local, std::vector<Obb>& to,
                    std::vector<geometry::ObbAxes>& axes_to) {
      to.push_back(Turned(local, theta, cos_t, sin_t));
      const geometry::ObbAxes axes = to.back().Axes();
      axes_to.push_back(axes);
      double l, h;
      ProjectObb(to.back(), axes, w.d, l, h);
      lo_d = std::min(lo_d, l);
      hi_d = std::max(hi_d, h);
      ProjectObb(to.back(), axes, w.n, l, h);
      lo_n = std::min(lo_n, l);
      hi_n = std::max(hi_n, h);
    };
    for (const MemberBox& b : g.boxes) take(b.box, world_, world_axes_);
    for (const Obb& r : g.rugs) take(r, world_rugs_, world_rug_axes_);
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
    world_bounds_.clear();
    Aabb2 all{{1e300, 1e300}, {-1e300, -1e300}};
    for (size_t i = 0; i < world_.size(); ++i) {
      Obb& b = world_[i];
      b.center = b.center + origin;
      world_bounds_.push_back(b.Bounds(world_axes_[i]));
      all = Merge(all, world_bounds_.back());
    }
    for (Obb& r : world_rugs_) r.center = r.center + origin;
    // Cheap rejections first: placed boxes and blocks by AABB, then SAT, then the polygon.
    const double gap = clearance_;
    if (!world_.empty()) {
      for (const PlacedBox& p : floor_) {
        if (!geometry::Overlaps(all, p.bounds, gap)) continue;
        for (size_t i = 0; i < world_.size(); ++i) {
          if (!geometry::Overlaps(world_bounds_[i], p.bounds, gap)) continue;
          if (geometry::Overlaps(world_[i], world_axes_[i], p.box, p.axes, gap))
            return std::nullopt;
        }
      }
    }
    for (size_t i = 0; i < world_rugs_.size(); ++i) {
      const Aabb2 rb = world_rugs_[i].Bounds(world_rug_axes_[i]);
      for (const PlacedBox& p : rugs_) {
        if (!geometry::Overlaps(rb, p.bounds)) continue;
        if (geometry::Overlaps(world_rugs_[i], world_rug_axes_[i], p.box, p.axes))
          return std::nullopt;
      }
    }
    if (clearance_ > options_.group_gap_m) {
      // Keeping a passage: a rug may run under another group's furniture, but not stop short of
      // it by less than the passage (the walkable area counts rugs as floor taken).
      auto narrow = [&](const Obb& a, const Aabb2& a_bounds, const PlacedBox& b) {
        return geometry::Overlaps(a_bounds, b.bounds, clearance_) &&
               geometry::Overlaps(a, b.box, clearance_) && !geometry::Overlaps(a, b.box);
      };
      for (const Obb& r : world_rugs_) {
        const Aabb2 rb = r.Bounds();
        for (const PlacedBox& p : floor_) {
          if (narrow(r, rb, p)) return std::nullopt;
        }
      }
      for (const PlacedBox& p : rugs_) {
        if (!geometry::Overlaps(all, p.bounds, clearance_)) continue;
        for (size_t i = 0; i < world_.size(); ++i) {
          if (narrow(world_[i], world_bounds_[i], p)) return std::nullopt;
        }
      }
      // Nor within the passage of a reflex corner: the arms of an L meet there.
      auto near = [&](const Obb& b, Vec2 corner) {
        const Vec2 d = geometry::Rotate(corner - b.center, -b.theta);
        const double dx = std::max(0.0, std::abs(d.x) - b.half.x);
        const double dz = std::max(0.0, std::abs(d.z) - b.half.z);
        return dx * dx + dz * dz < clearance_ * clearance_;
      };
      Aabb2 reach = all;
      for (const Obb& r : world_rugs_) reach = Merge(reach, r.Bounds());
      for (const Vec2& corner : reflex_) {
        if (corner.x < reach.min.x - clearance_ || corner.x > reach.max.x + clearance_ ||
            corner.z < reach.min.z - clearance_ || corner.z > reach.max.z + clearance_)
          continue;
        for (const Obb& b : world_) {
          if (near(b, corner)) return std::nullopt;
        }
        for (const Obb& r : world_rugs_) {
          if (near(r, corner)) return std::nullopt;
        }
      }
    }
    for (const Block& b : blocks_) {
      // A rug is no obstacle, but one that reaches into a door's swing is something to trip on.
      if (!b.window) {
        for (const Obb& r : world_rugs_) {
          if (geometry::Overlaps(r.Bounds(), b.bounds) && geometry::Overlaps(r, b.box))
            return std::nullopt;
        }
      }
      if (!geometry::Overlaps(all, b.bounds)) continue;
      for (size_t i = 0; i < world_.size(); ++i) {
        if (b.window && g.boxes[i].top <= b.mid_height) continue;
        if (!geometry::Overlaps(world_bounds_[i], b.bounds)) continue;
        if (geometry::Overlaps(world_[i], world_axes_[i], b.box, b.axes)) return std::nullopt;
      }
    }
    for (size_t i = 0; i < world_.size(); ++i) {
      if (!geometry::Contains(room_.shape, world_[i], world_axes_[i])) return std::nullopt;
    }
    for (size_t i = 0; i < world_rugs_.size(); ++i) {
      if (!geometry::Contains(room_.shape, world_rugs_[i], world_rug_axes_[i])) return std::nullopt;
    }
    PlacedGroup result;
    result.pose = {origin.x, 0, origin.z, theta};
    result.wall = c.wall;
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
    for (const PlacedBox& p : floor_) {
      if (p.top <= s.bottom) continue;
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
  std::vector<PlacedBox> floor_;  // every placed group's member boxes
  std::vector<PlacedBox> rugs_;   // every placed group's rugs
  std::vector<PlacedOnWall> placed_groups_;
  std::vector<Vec2> reflex_;  // the room's reflex (inward) corners
  // Clearance between groups in the current pass, and its random-pose budget (PlaceGroup).
  double clearance_;
  int64_t random_cap_;
  std::vector<std::optional<PlacedOnWall>> placed_by_group_;  // by group index
  std::vector<std::optional<HungOnWall>> hung_by_index_;      // by wall object index
  std::vector<Obb> hung_;
  std::vector<WallObjectShape> hung_shapes_;
  // Scratch, reused across candidates.
  std::vector<Candidate> candidates_;
  std::vector<Span> spans_;
  std::vector<std::pair<double, double>> blocked_;
  std::vector<Obb> world_, world_rugs_;
  std::vector<geometry::ObbAxes> world_axes_, world_rug_axes_;  // their Axes()
  std::vector<Aabb2> world_bounds_;
};

}  // namespace

void ComputeUnionArea(GroupShape& shape) {
  const bool rugs_only = shape.boxes.empty();
  std::vector<const Obb*> boxes;
  if (rugs_only) {
    for (const Obb& r : shape.rugs) boxes.push_back(&r);
  } else {
    for (const MemberBox& b : shape.boxes) boxes.push_back(&b.box);
  }
  double area = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    area += boxes[i]->Area();
    for (size_t j = 0; j < i; ++j) {
      if (!geometry::Overlaps(boxes[i]->Bounds(), boxes[j]->Bounds())) continue;
      area -= geometry::OverlapArea(*boxes[i], *boxes[j]);
    }
  }
  shape.area = std::max(0.0, area);
}

double OpenSideTurn(const geometry::Aabb2& root, const std::vector<geometry::Obb>& secondaries) {
  // Footprint area of the secondaries whose centre lies beyond each side: -Z, +Z, -X, +X.
  double beyond[4] = {0, 0, 0, 0};
  for (const Obb& s : secondaries) {
    if (s.center.z < root.min.z) beyond[0] += s.Area();
    if (s.center.z > root.max.z) beyond[1] += s.Area();
    if (s.center.x < root.min.x) beyond[2] += s.Area();
    if (s.center.x > root.max.x) beyond[3] += s.Area();
  }
  // The turn that brings each side to the back (-Z): Rotate(side, turn) = (0, -1).
  constexpr double kTurns[4] = {0, geometry::kPi, -geometry::kPi / 2, geometry::kPi / 2};
  int best = 0;
  for (int s = 1; s < 4; ++s) {
    if (beyond[s] < beyond[best] - 1e-9) best = s;
  }
  return kTurns[best];
}

ArrangeResult ArrangeGroups(const scene::Room& room, std::vector<GroupShape>& groups,
                            const std::vector<WallObjectShape>& wall_objects,
                            const LayoutOptions& options, base::Rng& rng, const Resampler& resample,
                            const Shedder& shed) {
  ArrangeResult result;
  result.groups.resize(groups.size());
  result.wall_objects.resize(wall_objects.size());
  Arranger arranger(room, options, rng);
  // Largest footprint first (paper 5.2); ties keep input order. A run goes as one block, at its
  // first piece's turn, its pieces in order.
  const int count = static_cast<int>(groups.size());
  std::vector<int> head(count), depth(count, 0);
  for (int i = 0; i < count; ++i) {
    head[i] = i;
    for (int f = groups[i].follows; f >= 0 && f < count && depth[i] < count;
         f = groups[f].follows) {
      head[i] = f;
      ++depth[i];
    }
  }
  std::vector<int> queue(groups.size());
  std::iota(queue.begin(), queue.end(), 0);
  std::stable_sort(queue.begin(), queue.end(), [&](int a, int b) {
    const double area_a = groups[head[a]].area, area_b = groups[head[b]].area;
    if (area_a != area_b) return area_a > area_b;
    if (head[a] != head[b]) return head[a] < head[b];
    return depth[a] < depth[b];
  });
  for (size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    int resamples = 0;
    bool degraded = false;
    for (;;) {
      // The passage between groups is kept on a group's first attempt only: a re-sampled or
      // degraded group is one that hardly fits.
      const bool first_attempt = resamples == 0 && !degraded;
      if (auto placed = arranger.PlaceGroup(groups[i], first_attempt, result.poses_tried)) {
        arranger.AddPlaced(*placed, groups[i], i);
        result.groups[i] = *placed;
        break;
      }
      if (arranger.Spent(result.poses_tried)) break;  // the rest stay unplaced
      if (!degraded && resamples < options.max_resamples && resample && resample(i, groups[i])) {
        ++resamples;
        continue;
      }
      if (!shed) break;
      std::optional<GroupShape> part = shed(i, groups[i]);
      if (!part) break;
      if (!degraded) ++result.groups_degraded;
      degraded = true;
      groups.push_back(std::move(*part));
      result.groups.emplace_back();
      // The shed part waits for its turn by area among the groups not tried yet (a shed sofa
      // before a desk), after those of equal area.
      const int added = static_cast<int>(groups.size()) - 1;
      auto at = queue.begin() + static_cast<std::ptrdiff_t>(q) + 1;
      while (at != queue.end() && groups[*at].area >= groups[added].area) ++at;
      queue.insert(at, added);
    }
  }
  for (size_t i = 0; i < wall_objects.size(); ++i) {
    result.wall_objects[i] =
        arranger.PlaceWallObject(wall_objects[i], static_cast<int>(i), result.poses_tried);
  }
  return result;
}

}  // namespace hl::layout
