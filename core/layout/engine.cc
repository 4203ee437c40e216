#include "core/layout/engine.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include "absl/strings/str_format.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "core/layout/arranging.h"
#include "core/layout/grouping.h"
#include "core/layout/sampling.h"

namespace hl::layout {
namespace {

using Clock = std::chrono::steady_clock;

int64_t MicrosSince(Clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count();
}

// Per-object facts the phases share.
struct ResolvedObject {
  std::shared_ptr<const scene::Model> catalog;  // null when the catalog does not know the model
  scene::Aabb3 bbox;
  scene::Tier tier = scene::Tier::kFloor;
  bool dominant = false;
  std::string category;
};

geometry::Aabb2 Union(const geometry::Aabb2& a, const geometry::Aabb2& b) {
  return {{std::min(a.min.x, b.min.x), std::min(a.min.z, b.min.z)},
          {std::max(a.max.x, b.max.x), std::max(a.max.z, b.max.z)}};
}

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

bool Groupable(scene::Tier tier) {
  return tier != scene::Tier::kWall && tier != scene::Tier::kCeiling;
}

}  // namespace

absl::StatusOr<LayoutOutcome> LayoutRoom(const scene::Room& room, const priors::PriorSource& priors,
                                         const LayoutOptions& options, uint64_t seed) {
  const Clock::time_point start = Clock::now();
  HL_RETURN_IF_ERROR(scene::ValidateRoom(room));
  LayoutOutcome outcome;
  scene::RoomLayout& layout = outcome.layout;
  scene::LayoutStats& stats = layout.stats;
  layout.room_id = room.id;
  layout.seed = seed;
  const size_t n = room.objects.size();

  // Prior fetch: models, each dominant's secondaries, the pairwise priors and chains of each edge.
  Clock::time_point phase = Clock::now();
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
        const bool coherent = PriorCoherence(*pairwise) >= options.min_coherence;
        edge_priors.push_back({am, bm, std::move(pairwise), std::move(chains), coherent});
        e = static_cast<int>(edge_priors.size()) - 1;
      }
      if (!edge_priors[e].coherent) continue;
      const auto& chains = edge_priors[e].chains;
      const uint32_t capacity = chains != nullptr ? std::max<uint32_t>(1, chains->Capacity()) : 1;
      edges.push_back({static_cast<int>(a), static_cast<int>(b), capacity});
    }
  }
  stats.prior_fetch_us += MicrosSince(phase);

  // Coherent grouping.
  phase = Clock::now();
  base::Rng root_rng(seed);
  base::Rng group_rng = root_rng.Fork(1);
  base::Rng sample_rng = root_rng.Fork(2);
  base::Rng arrange_rng = root_rng.Fork(3);
  const Grouping grouping = BuildCoherentGroups(nodes, edges, group_rng);
  stats.grouping_us = MicrosSince(phase);

  // In-group sampling.
  phase = Clock::now();
  std::vector<SampleNode> sample_nodes(n);
  for (size_t i = 0; i < n; ++i)
    sample_nodes[i] = {&room.objects[i].model_id, room.objects[i].scale};
  std::vector<scene::Transform> local(n);
  SampleCounters counters;
  std::vector<int> floor_groups;  // indices into grouping.groups, arranged as rectangles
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
                                   options.hyper, sample_rng, local, outcome.missing_hyper,
                                   counters));
    floor_groups.push_back(static_cast<int>(g));
  }
  stats.hyper_used = counters.hyper_used;
  stats.hyper_missing = counters.hyper_missing;
  stats.hyper_fallback = counters.hyper_fallback;
  stats.prior_fetch_us += counters.fetch_us;
  stats.sampling_us = MicrosSince(phase) - counters.fetch_us;
  stats.groups = static_cast<int>(grouping.groups.size());
  std::sort(
      outcome.missing_hyper.begin(), outcome.missing_hyper.end(),
      [](const priors::HyperKey& a, const priors::HyperKey& b) { return a.Encode() < b.Encode(); });

  // Group shapes and the crowding degree.
  auto shape_of = [&](const CoherentGroup& group, GroupShape& s) {
    const priors::WallPriors* wall = s.wall;
    s = GroupShape{};
    s.wall = wall;
    int collide_tier = 99;  // the lowest non-rug tier among members: floor, else surface
    for (int m : group.members) {
      const scene::Tier t = resolved[m].tier;
      if (t != scene::Tier::kRug) collide_tier = std::min(collide_tier, static_cast<int>(t));
    }
    bool have_extent = false, have_footprint = false;
    for (int m : group.members) {
      const scene::Object& o = room.objects[m];
      const geometry::Aabb2 b = scene::Footprint(resolved[m].bbox, o.scale, local[m]).Bounds();
      s.extent = have_extent ? Union(s.extent, b) : b;
      have_extent = true;
      s.height = std::max(s.height, scene::TopHeight(resolved[m].bbox, o.scale, local[m]));
      const int t = static_cast<int>(resolved[m].tier);
      if (resolved[m].tier == scene::Tier::kRug) {
        s.rug = s.has_rug ? Union(s.rug, b) : b;
        s.has_rug = true;
      }
      if (t == collide_tier || (collide_tier == 99 && t == static_cast<int>(scene::Tier::kRug))) {
        s.footprint = have_footprint ? Union(s.footprint, b) : b;
        have_footprint = true;
      }
    }
    s.floor_layer = collide_tier != 99;
  };
  std::vector<GroupShape> shapes(floor_groups.size());
  std::vector<std::shared_ptr<const priors::WallPriors>> wall_priors(floor_groups.size());
  double footprint_sum = 0;
  for (size_t k = 0; k < floor_groups.size(); ++k) {
    const CoherentGroup& group = grouping.groups[floor_groups[k]];
    HL_ASSIGN_OR_RETURN(wall_priors[k], priors.GetWall(room.objects[group.root].model_id));
    shapes[k].wall = wall_priors[k].get();
    shape_of(group, shapes[k]);
    footprint_sum += shapes[k].footprint.Area();
  }
  stats.crowding = footprint_sum / room.shape.Area();

  if (!outcome.missing_hyper.empty()) {
    // The room waits for its hyper-relations (design 5): no layout yet.
    stats.total_us = MicrosSince(start);
    return outcome;
  }

  // Geometric arranging.
  phase = Clock::now();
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
  // A group that does not fit gets another in-group sample (its own stream, so the other groups'
  // draws do not change).
  base::Rng resample_rng = root_rng.Fork(4);
  absl::Status resample_status;
  std::vector<priors::HyperKey> no_keys;
  const Resampler resample = [&](int k, GroupShape& shape) {
    const CoherentGroup& group = grouping.groups[floor_groups[k]];
    if (group.members.size() < 2 || !resample_status.ok()) return false;
    SampleCounters ignored;
    resample_status = SampleGroup(group, grouping, sample_nodes, edge_priors, priors, options.hyper,
                                  resample_rng, local, no_keys, ignored);
    if (!resample_status.ok()) return false;
    shape_of(group, shape);
    return true;
  };
  const ArrangeResult arranged =
      ArrangeGroups(room, absl::MakeSpan(shapes), hung, options, arrange_rng, resample);
  HL_RETURN_IF_ERROR(resample_status);
  stats.arranging_us = MicrosSince(phase);
  stats.poses_tried = arranged.poses_tried;

  // Compose: group pose down the tree to every member.
  layout.objects.resize(n);
  for (size_t i = 0; i < n; ++i) {
    scene::ObjectLayout& ol = layout.objects[i];
    ol.object_id = room.objects[i].id;
    ol.transform = room.objects[i].transform;
    ol.group_id = grouping.group_of[i];
    ol.local_bbox = resolved[i].bbox;
    if (grouping.parent[i] >= 0) ol.parent_id = room.objects[grouping.parent[i]].id;
    ol.placed = resolved[i].tier == scene::Tier::kCeiling;
  }
  for (size_t k = 0; k < floor_groups.size(); ++k) {
    const CoherentGroup& group = grouping.groups[floor_groups[k]];
    if (!arranged.groups[k]) {
      ++stats.groups_discarded;
      stats.objects_discarded += static_cast<int>(group.members.size());
      continue;
    }
    for (int m : group.members) {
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
    const scene::Object& o = room.objects[i];
    const scene::Vec3 bc = resolved[i].bbox.Center();
    const geometry::Vec2 offset = geometry::Rotate({bc.x * o.scale.x, bc.z * o.scale.z}, c.theta);
    const double bottom_offset = resolved[i].bbox.min.y * o.scale.y;
    layout.objects[i].transform = {c.x - offset.x, c.y - bottom_offset, c.z - offset.z, c.theta};
    layout.objects[i].placed = true;
  }
  stats.total_us = MicrosSince(start);
  return outcome;
}

}  // namespace hl::layout
