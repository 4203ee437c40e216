#include "core/layout/engine.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "core/layout/arranging.h"
#include "core/layout/ceiling.h"
#include "core/layout/grouping.h"
#include "core/layout/sampling.h"

namespace hl::layout {
namespace {

int64_t MicrosSince(base::Env& env, int64_t start_us) { return env.NowMicros() - start_us; }

// Per-object facts the phases share.
struct ResolvedObject {
  std::shared_ptr<const scene::Model> catalog;  // null when the catalog does not know the model
  scene::Aabb3 bbox;
  scene::Tier tier = scene::Tier::kFloor;
  bool dominant = false;
  std::string category;
};

absl::StatusOr<std::vector<ResolvedObject>> ResolveObjects(const scene::Room& room,
                                                           const priors::PriorSource& priors) {
  std::vector<ResolvedObject> out(room.objects.size());
  const double floor_area = room.shape.Area();
  for (size_t i = 0; i < room.objects.size(); ++i) {
    const scene::Object& o = room.objects[i];
    ResolvedObject& r = out[i];
    HL_ASSIGN_OR_RETURN(r.catalog, priors.GetModel(o.model_id));
    if (r.catalog != nullptr) {
      r.bbox = r.catalog->bbox;
      r.tier = r.catalog->tier;
      r.dominant = r.catalog->dominant;
      r.category = r.catalog->category;
    } else if (o.local_bbox) {
      r.bbox = *o.local_bbox;
    } else {
      return absl::InvalidArgumentError(
          absl::StrFormat("room '%s': objects[%d] ('%s').modelId: model '%s' is not in the catalog "
                          "and the object has "
                          "no bbox",
                          room.id, i, o.id, o.model_id));
    }
    const scene::Vec3 size = r.bbox.Size();
    const double area = size.x * o.scale.x * size.z * o.scale.z;
    if (r.tier != scene::Tier::kCeiling && r.tier != scene::Tier::kWall && area > floor_area) {
      return absl::InvalidArgumentError(
          absl::StrFormat("room '%s': objects[%d] ('%s').bbox: footprint %.2f m^2 is larger than "
                          "the room (%.2f m^2)",
                          room.id, i, o.id, area, floor_area));
    }
  }
  return out;
}

// Seats may tuck under supports (design 7): matched on the words of the category.
bool IsSeat(absl::string_view category) {
  const std::string c = scene::NormalizeCategory(category);
  for (absl::string_view w : {"chair", "stool", "seat"}) {
    if (absl::StrContains(c, w)) return true;
  }
  return false;
}
bool IsSupport(absl::string_view category) {
  const std::string c = scene::NormalizeCategory(category);
  if (absl::StrContains(c, "side") || absl::StrContains(c, "night") || absl::StrContains(c, "end"))
    return false;
  return absl::StrContains(c, "table") || absl::StrContains(c, "desk");
}

bool Groupable(scene::Tier tier) {
  return tier != scene::Tier::kWall && tier != scene::Tier::kCeiling;
}

}  // namespace

absl::Status ValidateLayoutOptions(const LayoutOptions& options) {
  const std::pair<const char*, double> distances[] = {
      {"door_clearance_m", options.door_clearance_m},
      {"window_clearance_m", options.window_clearance_m},
      {"wall_gap_m", options.wall_gap_m},
      {"group_gap_m", options.group_gap_m},
      {"passage_m", options.passage_m}};
  for (const auto& [name, value] : distances) {
    if (!std::isfinite(value) || std::abs(value) > kMaxLayoutDistanceM) {
      return absl::InvalidArgumentError(absl::StrCat("layout options: ", name, ": ", value,
                                                     " must be finite and within ",
                                                     kMaxLayoutDistanceM, " m"));
    }
  }
  if (options.max_density_level < 0 || options.max_density_level > kMaxDensityLevel) {
    return absl::InvalidArgumentError(
        absl::StrCat("layout options: max_density_level: ", options.max_density_level,
                     " must be in [0, ", kMaxDensityLevel, "]"));
  }
  const std::pair<const char*, int> counts[] = {
      {"max_random_poses", options.max_random_poses},
      {"max_passage_random_poses", options.max_passage_random_poses},
      {"max_resamples", options.max_resamples},
      {"max_poses_per_room", options.max_poses_per_room}};
  for (const auto& [name, value] : counts) {
    if (value < 0 || value > kMaxPosesPerAttempt) {
      return absl::InvalidArgumentError(absl::StrCat("layout options: ", name, ": ", value,
                                                     " must be in [0, ", kMaxPosesPerAttempt, "]"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<LayoutOutcome> LayoutRoom(const scene::Room& room, const priors::PriorSource& priors,
                                         const LayoutOptions& options, uint64_t seed) {
  base::Env& env = *options.env;
  const int64_t start = env.NowMicros();
  HL_RETURN_IF_ERROR(scene::ValidateRoom(room));
  HL_RETURN_IF_ERROR(ValidateLayoutOptions(options));
  LayoutOutcome outcome;
  scene::RoomLayout& layout = outcome.layout;
  scene::LayoutStats& stats = layout.stats;
  layout.room_id = room.id;
  layout.seed = seed;
  const size_t n = room.objects.size();

  // Prior fetch: models, each dominant's secondaries, the pairwise priors and chains of each edge.
  int64_t phase = env.NowMicros();
  HL_ASSIGN_OR_RETURN(std::vector<ResolvedObject> resolved, ResolveObjects(room, priors));
  std::vector<EdgePriors> edge_priors;
  std::vector<GroupingEdge> edges;
  std::vector<GroupingNode> nodes(n);
  for (size_t i = 0; i < n; ++i) {
    const scene::Object& o = room.objects[i];
    const scene::Vec3 size = resolved[i].bbox.Size();
    nodes[i] = {o.model_id, resolved[i].category, resolved[i].dominant, Groupable(resolved[i].tier),
                size.x * o.scale.x * size.z * o.scale.z};
  }
  for (size_t a = 0; a < n; ++a) {
    if (!nodes[a].dominant || !nodes[a].groupable) continue;
    const std::string& am = nodes[a].model_id;
    HL_ASSIGN_OR_RETURN(std::shared_ptr<const std::vector<std::string>> secondaries,
                        priors.GetSecondaries(am));
    if (secondaries == nullptr) continue;
    for (size_t b = 0; b < n; ++b) {
      if (b == a || !nodes[b].groupable) continue;
      const std::string& bm = nodes[b].model_id;
      if (!std::binary_search(secondaries->begin(), secondaries->end(), bm)) continue;
      int e = FindEdge(edge_priors, am, bm);
      if (e < 0) {
        HL_ASSIGN_OR_RETURN(std::shared_ptr<const priors::PairwisePriors> pairwise,
                            priors.GetPairwise(am, bm));
        if (pairwise == nullptr || pairwise->poses.empty()) continue;
        HL_ASSIGN_OR_RETURN(std::shared_ptr<const priors::PatternChains> chains,
                            priors.GetChains(am, bm));
        const priors::PairwisePriors& p = *pairwise;
        const bool coherent =
            p.coherence.Get([&p] { return PriorCoherence(p); }) >= options.min_coherence;
        edge_priors.push_back({am, bm, std::move(pairwise), std::move(chains), coherent});
        e = static_cast<int>(edge_priors.size()) - 1;
      }
      if (!edge_priors[e].coherent) continue;
      const auto& chains = edge_priors[e].chains;
      const uint32_t capacity = chains != nullptr ? std::max<uint32_t>(1, chains->Capacity()) : 1;
      edges.push_back({static_cast<int>(a), static_cast<int>(b), capacity});
    }
  }
  stats.prior_fetch_us += MicrosSince(env, phase);

  // Coherent grouping.
  phase = env.NowMicros();
  base::Rng root_rng(seed);
  base::Rng group_rng = root_rng.Fork(1);
  base::Rng sample_rng = root_rng.Fork(2);
  base::Rng arrange_rng = root_rng.Fork(3);
  const Grouping grouping = BuildCoherentGroups(nodes, edges, group_rng);
  stats.grouping_us = MicrosSince(env, phase);

  // In-group sampling.
  phase = env.NowMicros();
  std::vector<SampleNode> sample_nodes(n);
  for (size_t i = 0; i < n; ++i)
    sample_nodes[i] = {
        &room.objects[i].model_id, room.objects[i].scale,        &resolved[i].bbox,
        resolved[i].tier,          IsSeat(resolved[i].category), IsSupport(resolved[i].category)};
  std::vector<scene::Transform> local(n);
  SampleCounters counters;
  std::vector<int> floor_groups;  // indices into grouping.groups, arranged by footprint
  std::vector<int> wall_objects;  // object indices
  for (size_t g = 0; g < grouping.groups.size(); ++g) {
    const CoherentGroup& group = grouping.groups[g];
    const scene::Tier root_tier = resolved[group.root].tier;
    if (root_tier == scene::Tier::kCeiling) continue;
    if (root_tier == scene::Tier::kWall) {
      wall_objects.push_back(group.root);
      continue;
    }
    HL_RETURN_IF_ERROR(SampleGroup(group, grouping, sample_nodes, edge_priors, priors,
                                   options.hyper, sample_rng, local, outcome.missing_hyper, env,
                                   counters));
    floor_groups.push_back(static_cast<int>(g));
  }
  stats.hyper_used = counters.hyper_used;
  stats.hyper_missing = counters.hyper_missing;
  stats.hyper_fallback = counters.hyper_fallback;
  stats.prior_fetch_us += counters.fetch_us;
  stats.sampling_us = MicrosSince(env, phase) - counters.fetch_us;
  stats.groups = static_cast<int>(grouping.groups.size());
  std::sort(
      outcome.missing_hyper.begin(), outcome.missing_hyper.end(),
      [](const priors::HyperKey& a, const priors::HyperKey& b) { return a.Encode() < b.Encode(); });

  // What the arranger places: at first one unit per floor group; a group that sheds a secondary
  // leaves a smaller unit and the shed subtree becomes a unit of its own (appended).
  struct Unit {
    int root = -1;
    std::vector<int> members;  // root first, then breadth first
  };
  std::vector<Unit> units(floor_groups.size());
  for (size_t k = 0; k < floor_groups.size(); ++k) {
    const CoherentGroup& group = grouping.groups[floor_groups[k]];
    units[k] = {group.root, group.members};
  }
  const size_t first_shed = units.size();
  // Removes `victim` and what it carries from `unit`: the removed part, in its own frame (its
  // root's: the others keep their pose relative to it).
  auto detach = [&](Unit& unit, int victim) {
    auto in_unit = [&](int m) {
      return std::find(unit.members.begin(), unit.members.end(), m) != unit.members.end();
    };
    Unit part{victim, {victim}};
    for (size_t q = 0; q < part.members.size(); ++q) {
      for (int c : grouping.children[part.members[q]]) {
        if (in_unit(c)) part.members.push_back(c);
      }
    }
    Unit rest{unit.root, {}};
    for (int m : unit.members) {
      if (std::find(part.members.begin(), part.members.end(), m) == part.members.end())
        rest.members.push_back(m);
    }
    unit = std::move(rest);
    const scene::Transform base = local[victim];
    for (int m : part.members) local[m] = scene::Relative(base, local[m]);
    return part;
  };
  // A surface object that collides with a member placed before it first looks for another spot on
  // the top of the member it stands on (a laptop beside the computer rather than alone on the
  // floor): a grid over that top, nearest its drawn pose first.
  auto collides_before = [&](const Unit& unit, size_t i) {
    for (size_t j = 0; j < i; ++j) {
      if (MembersCollide(sample_nodes, local, unit.members[i], unit.members[j])) return true;
    }
    return false;
  };
  auto move_on_support = [&](const Unit& unit, size_t i) {
    const int m = unit.members[i];
    const int p = grouping.parent[m];
    if (p < 0 || resolved[m].tier != scene::Tier::kSurface) return false;
    const scene::Object& po = room.objects[p];
    const scene::Object& mo = room.objects[m];
    const geometry::Obb top = scene::Footprint(resolved[p].bbox, po.scale, local[p]);
    const double top_y = scene::TopHeight(resolved[p].bbox, po.scale, local[p]);
    const scene::Transform drawn = local[m];
    const geometry::Vec2 drawn_centre = scene::Footprint(resolved[m].bbox, mo.scale, drawn).center;
    // The object's half extents along the top's axes; its centre ranges over what keeps it on top.
    const scene::Vec3 size = resolved[m].bbox.Size();
    const double hx = size.x * mo.scale.x / 2, hz = size.z * mo.scale.z / 2;
    const double turn = drawn.theta - top.theta;
    const double ex = std::abs(std::cos(turn)) * hx + std::abs(std::sin(turn)) * hz;
    const double ez = std::abs(std::sin(turn)) * hx + std::abs(std::cos(turn)) * hz;
    const double room_x = top.half.x - ex, room_z = top.half.z - ez;
    if (room_x < 0 || room_z < 0) return false;
    constexpr int kAcross = 13, kDeep = 5;
    std::vector<geometry::Vec2> spots;
    for (int a = 0; a < kAcross; ++a) {
      for (int b = 0; b < kDeep; ++b) {
        const geometry::Vec2 u{room_x * (2.0 * a / (kAcross - 1) - 1),
                               room_z * (2.0 * b / (kDeep - 1) - 1)};
        spots.push_back(top.center + geometry::Rotate(u, top.theta));
      }
    }
    std::stable_sort(spots.begin(), spots.end(), [&](geometry::Vec2 x, geometry::Vec2 y) {
      return geometry::Distance(x, drawn_centre) < geometry::Distance(y, drawn_centre);
    });
    for (const geometry::Vec2& spot : spots) {
      local[m] = scene::PoseForFootprint(resolved[m].bbox, mo.scale, spot, top_y, drawn.theta);
      if (!collides_before(unit, i)) return true;
    }
    local[m] = drawn;
    return false;
  };
  // A member that still collides with one placed before it after the in-group draws stands on its
  // own (with what it carries): the priors do not force a collision into a group. Such groups are
  // not re-sampled (their members' frames changed).
  std::vector<bool> split(units.size(), false);
  for (size_t k = 0; k < first_shed; ++k) {
    for (size_t i = 1; i < units[k].members.size(); ++i) {
      const int m = units[k].members[i];
      if (!collides_before(units[k], i) || move_on_support(units[k], i)) continue;
      Unit part = detach(units[k], m);
      units.push_back(std::move(part));
      split[k] = true;
      --i;  // the next member took index i
    }
  }
  for (bool s : split) stats.groups_degraded += s ? 1 : 0;
  // A unit's shape: the union of its members' oriented footprints in the unit frame.
  auto shape_of = [&](const Unit& unit, GroupShape& s) {
    const priors::WallPriors* wall = s.wall;
    const int follows = s.follows;
    const bool starts_run = s.starts_run;
    s = GroupShape{};
    s.wall = wall;
    s.follows = follows;
    s.starts_run = starts_run;
    std::vector<geometry::Obb> secondaries;
    geometry::Aabb2 root_bounds;
    for (int m : unit.members) {
      const scene::Object& o = room.objects[m];
      const geometry::Obb b = scene::Footprint(resolved[m].bbox, o.scale, local[m]);
      const double top = scene::TopHeight(resolved[m].bbox, o.scale, local[m]);
      s.height = std::max(s.height, top);
      if (m == unit.root) root_bounds = b.Bounds();
      if (resolved[m].tier == scene::Tier::kRug) {
        s.rugs.push_back(b);
        continue;
      }
      s.boxes.push_back({b, top});
      if (m != unit.root && resolved[m].tier == scene::Tier::kFloor) secondaries.push_back(b);
    }
    s.turn = OpenSideTurn(root_bounds, secondaries);
    ComputeUnionArea(s);
  };
  std::vector<GroupShape> shapes(units.size());
  std::vector<std::shared_ptr<const priors::WallPriors>> wall_priors(units.size());
  double footprint_sum = 0;
  for (size_t k = 0; k < units.size(); ++k) {
    HL_ASSIGN_OR_RETURN(wall_priors[k], priors.GetWall(room.objects[units[k].root].model_id));
    shapes[k].wall = wall_priors[k].get();
    shape_of(units[k], shapes[k]);
    footprint_sum += shapes[k].area;
  }
  stats.crowding = footprint_sum / room.shape.Area();
  // Runs: the pieces of one run family (counters, wardrobes, shelving) follow one another along
  // the walls, in input order.
  auto chain_runs = [&](size_t count, auto root_of, auto set_follows) {
    std::vector<std::pair<absl::string_view, int>> last;  // family -> its latest piece
    for (size_t k = 0; k < count; ++k) {
      const absl::string_view family = scene::RunFamilyForCategory(resolved[root_of(k)].category);
      if (family.empty()) continue;
      auto it =
          std::find_if(last.begin(), last.end(), [&](const auto& e) { return e.first == family; });
      if (it == last.end()) {
        last.emplace_back(family, static_cast<int>(k));
      } else {
        set_follows(k, it->second);
        it->second = static_cast<int>(k);
      }
    }
  };
  chain_runs(
      units.size(), [&](size_t k) { return units[k].root; },
      [&](size_t k, int f) {
        shapes[k].follows = f;
        shapes[f].starts_run = shapes[f].follows < 0;
      });

  if (!outcome.missing_hyper.empty()) {
    // The room waits for its hyper-relations (design 5): no layout yet.
    stats.total_us = MicrosSince(env, start);
    return outcome;
  }

  // Geometric arranging.
  phase = env.NowMicros();
  std::vector<WallObjectShape> hung(wall_objects.size());
  for (size_t k = 0; k < wall_objects.size(); ++k) {
    const scene::Object& o = room.objects[wall_objects[k]];
    const scene::Vec3 size = resolved[wall_objects[k]].bbox.Size();
    WallObjectShape& s = hung[k];
    s.width = size.x * o.scale.x;
    s.depth = std::max(size.z * o.scale.z, 1e-3);
    // The height it was hung at; an input at floor level gets its centre at 1.5 m.
    const double bottom_offset = resolved[wall_objects[k]].bbox.min.y * o.scale.y;
    const double height = size.y * o.scale.y;
    const double y =
        o.transform.y > 1e-6 ? o.transform.y : std::max(0.0, 1.5 - height / 2 - bottom_offset);
    s.bottom = y + bottom_offset;
    s.top = s.bottom + height;
  }
  chain_runs(
      wall_objects.size(), [&](size_t k) { return wall_objects[k]; },
      [&](size_t k, int f) {
        hung[k].follows = f;
        hung[f].starts_run = hung[f].follows < 0;
      });
  // A group that does not fit gets another in-group sample (its own stream, so the other groups'
  // draws do not change).
  base::Rng resample_rng = root_rng.Fork(4);
  absl::Status callback_status;
  std::vector<priors::HyperKey> no_keys;
  const Resampler resample = [&](int k, GroupShape& shape) {
    if (static_cast<size_t>(k) >= first_shed || split[k] || !callback_status.ok()) return false;
    const CoherentGroup& group = grouping.groups[floor_groups[k]];
    if (group.members.size() < 2) return false;
    SampleCounters ignored;
    callback_status = SampleGroup(group, grouping, sample_nodes, edge_priors, priors, options.hyper,
                                  resample_rng, local, no_keys, env, ignored);
    if (!callback_status.ok()) return false;
    shape_of(units[k], shape);
    return true;
  };
  // The least essential secondary goes first: a rug, else the smallest floor member, with the
  // objects it carries; it is tried later as a group of its own. Surface objects stay on their
  // support.
  const Shedder shed = [&](int k, GroupShape& shape) -> std::optional<GroupShape> {
    if (!callback_status.ok()) return std::nullopt;
    const Unit& unit = units[k];
    int victim = -1;
    auto essential = [&](int m) {
      return std::make_pair(resolved[m].tier == scene::Tier::kRug ? 0 : 1, nodes[m].area);
    };
    for (int m : unit.members) {
      const scene::Tier t = resolved[m].tier;
      if (m == unit.root || (t != scene::Tier::kFloor && t != scene::Tier::kRug)) continue;
      if (victim < 0 || essential(m) < essential(victim)) victim = m;
    }
    if (victim < 0) return std::nullopt;
    Unit part = detach(units[k], victim);
    absl::StatusOr<std::shared_ptr<const priors::WallPriors>> wall =
        priors.GetWall(room.objects[victim].model_id);
    if (!wall.ok()) {
      callback_status = wall.status();
      return std::nullopt;
    }
    shape_of(units[k], shape);
    GroupShape part_shape;
    part_shape.wall = wall->get();
    wall_priors.push_back(*std::move(wall));
    shape_of(part, part_shape);
    units.push_back(std::move(part));
    return part_shape;
  };
  const ArrangeResult arranged =
      ArrangeGroups(room, shapes, hung, options, arrange_rng, resample, shed);
  HL_RETURN_IF_ERROR(callback_status);
  stats.arranging_us = MicrosSince(env, phase);
  stats.poses_tried = arranged.poses_tried;
  stats.groups_degraded += arranged.groups_degraded;

  // Compose: group pose down the tree to every member.
  layout.objects.resize(n);
  for (size_t i = 0; i < n; ++i) {
    scene::ObjectLayout& ol = layout.objects[i];
    ol.object_id = room.objects[i].id;
    ol.transform = room.objects[i].transform;
    ol.group_id = grouping.group_of[i];
    ol.local_bbox = resolved[i].bbox;
    if (grouping.parent[i] >= 0) ol.parent_id = room.objects[grouping.parent[i]].id;
  }
  for (size_t k = 0; k < units.size(); ++k) {
    const Unit& unit = units[k];
    if (k >= first_shed) {
      // Placed on its own: a group of its own, under a new id after the coherent groups.
      const int id = static_cast<int>(grouping.groups.size() + (k - first_shed));
      for (int m : unit.members) layout.objects[m].group_id = id;
      layout.objects[unit.root].parent_id.clear();
    }
    if (!arranged.groups[k]) {
      ++stats.groups_discarded;
      stats.objects_discarded += static_cast<int>(unit.members.size());
      continue;
    }
    if (k >= first_shed) stats.objects_alone += static_cast<int>(unit.members.size());
    for (int m : unit.members) {
      layout.objects[m].transform = scene::Compose(arranged.groups[k]->pose, local[m]);
      layout.objects[m].placed = true;
    }
  }
  for (size_t k = 0; k < wall_objects.size(); ++k) {
    const int i = wall_objects[k];
    if (!arranged.wall_objects[k]) {
      ++stats.groups_discarded;
      ++stats.objects_discarded;
      continue;
    }
    const scene::Transform& c = *arranged.wall_objects[k];
    layout.objects[i].transform =
        scene::PoseForFootprint(resolved[i].bbox, room.objects[i].scale, {c.x, c.z}, c.y, c.theta);
    layout.objects[i].placed = true;
  }
  // Ceiling objects last: they hang clear of everything that stands tall enough to reach them.
  std::vector<CeilingObject> ceiling;
  std::vector<int> ceiling_index;
  for (size_t i = 0; i < n; ++i) {
    if (resolved[i].tier != scene::Tier::kCeiling) continue;
    ceiling.push_back({&resolved[i].bbox, room.objects[i].scale, room.objects[i].transform});
    ceiling_index.push_back(static_cast<int>(i));
  }
  if (!ceiling.empty()) {
    std::vector<PlacedExtent> standing;
    for (size_t i = 0; i < n; ++i) {
      if (resolved[i].tier == scene::Tier::kCeiling || !layout.objects[i].placed) continue;
      const scene::Vec3& scale = room.objects[i].scale;
      const scene::Transform& t = layout.objects[i].transform;
      standing.push_back({scene::Footprint(resolved[i].bbox, scale, t),
                          t.y + resolved[i].bbox.min.y * scale.y,
                          scene::TopHeight(resolved[i].bbox, scale, t)});
    }
    std::vector<size_t> by_area;
    for (size_t k = 0; k < units.size(); ++k) {
      if (arranged.groups[k]) by_area.push_back(k);
    }
    std::stable_sort(by_area.begin(), by_area.end(),
                     [&](size_t a, size_t b) { return shapes[a].area > shapes[b].area; });
    std::vector<geometry::Vec2> anchors;
    for (size_t k : by_area) {
      const int r = units[k].root;
      anchors.push_back(
          scene::Footprint(resolved[r].bbox, room.objects[r].scale, layout.objects[r].transform)
              .center);
    }
    const std::vector<std::optional<scene::Transform>> poses =
        PlaceCeilingObjects(room, ceiling, standing, anchors);
    for (size_t k = 0; k < poses.size(); ++k) {
      scene::ObjectLayout& ol = layout.objects[ceiling_index[k]];
      if (!poses[k]) {
        ++stats.groups_discarded;
        ++stats.objects_discarded;
        continue;
      }
      ol.transform = *poses[k];
      ol.placed = true;
    }
  }
  stats.total_us = MicrosSince(env, start);
  return outcome;
}

}  // namespace hl::layout
