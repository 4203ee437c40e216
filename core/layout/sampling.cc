#include "core/layout/sampling.h"

#include <algorithm>
#include <cstdint>

#include "absl/strings/str_format.h"
#include "absl/types/span.h"

namespace hl::layout {
namespace {

// The child's transform in the group frame from its pose relative to the parent; the position is
// scaled by the parent's scale (design 3.1 divides by it when learning).
scene::Transform Place(const scene::Transform& parent_local, const scene::Vec3& parent_scale,
                       const priors::RelativePose& pose) {
  const scene::Transform scaled{pose.x * parent_scale.x, pose.y * parent_scale.y,
                                pose.z * parent_scale.z, pose.theta};
  return scene::Compose(parent_local, scaled);
}

const priors::RelativePose& RandomPose(const priors::PairwisePriors& p, base::Rng& rng) {
  return p.poses[rng.Below(p.poses.size())];
}

// Draws of one pose (or of one chain or hyper-prior for several) before the last is kept.
constexpr int kDraws = 8;

// True when any of `objects` collides with a member in `placed` or with another of `objects`.
bool AnyCollision(absl::Span<const SampleNode> nodes, const std::vector<scene::Transform>& local,
                  const std::vector<int>& placed, absl::Span<const int> objects) {
  for (size_t i = 0; i < objects.size(); ++i) {
    for (int p : placed) {
      if (MembersCollide(nodes, local, objects[i], p)) return true;
    }
    for (size_t j = 0; j < i; ++j) {
      if (MembersCollide(nodes, local, objects[i], objects[j])) return true;
    }
  }
  return false;
}

}  // namespace

bool MembersCollide(absl::Span<const SampleNode> nodes, const std::vector<scene::Transform>& local,
                    int a, int b) {
  const SampleNode& x = nodes[a];
  const SampleNode& y = nodes[b];
  if (x.bbox == nullptr || y.bbox == nullptr) return false;
  for (scene::Tier t : {x.tier, y.tier}) {
    if (t == scene::Tier::kRug || t == scene::Tier::kWall || t == scene::Tier::kCeiling)
      return false;
  }
  if ((x.seat && y.support) || (y.seat && x.support)) return false;
  const double xb = local[a].y + x.bbox->min.y * x.scale.y;
  const double xt = local[a].y + x.bbox->max.y * x.scale.y;
  const double yb = local[b].y + y.bbox->min.y * y.scale.y;
  const double yt = local[b].y + y.bbox->max.y * y.scale.y;
  if (std::min(xt, yt) - std::max(xb, yb) <= 0.02) return false;
  // A seat under something standing on a surface is tucked under that surface.
  if ((x.seat && yb >= 0.3) || (y.seat && xb >= 0.3)) return false;
  const geometry::Obb fa = scene::Footprint(*x.bbox, x.scale, local[a]);
  const geometry::Obb fb = scene::Footprint(*y.bbox, y.scale, local[b]);
  if (!geometry::Overlaps(fa.Bounds(), fb.Bounds())) return false;
  return geometry::OverlapArea(fa, fb) > 1e-3;
}

int FindEdge(const std::vector<EdgePriors>& edges, absl::string_view parent_model,
             absl::string_view child_model) {
  for (size_t i = 0; i < edges.size(); ++i) {
    if (edges[i].parent_model == parent_model && edges[i].child_model == child_model) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

absl::Status SampleGroup(const CoherentGroup& group, const Grouping& grouping,
                         absl::Span<const SampleNode> nodes, const std::vector<EdgePriors>& edges,
                         const priors::PriorSource& priors, HyperMode mode, base::Rng& rng,
                         std::vector<scene::Transform>& local,
                         std::vector<priors::HyperKey>& missing, base::Env& env,
                         SampleCounters& counters) {
  local[group.root] = scene::Transform{};
  std::vector<int> kids;
  std::vector<int> placed = {group.root};  // members placed so far
  for (int m : group.members) {            // breadth first: a parent is placed before its children
    const auto& children = grouping.children[m];
    if (children.empty()) continue;
    const std::string& parent_model = *nodes[m].model_id;
    auto edge = [&](int child) -> const EdgePriors& {
      return edges[FindEdge(edges, parent_model, *nodes[child].model_id)];
    };
    const bool all_same = std::all_of(children.begin(), children.end(), [&](int c) {
      return *nodes[c].model_id == *nodes[children[0]].model_id;
    });
    if (all_same) {
      const EdgePriors& e = edge(children[0]);
      const size_t k = children.size();
      const std::vector<uint32_t>* chain = nullptr;
      if (k > 1 && e.chains != nullptr && !e.chains->chains.empty()) {
        // A random chain long enough for k copies; its first k entries.
        std::vector<const std::vector<uint32_t>*> fitting;
        for (const auto& c : e.chains->chains) {
          if (c.size() >= k) fitting.push_back(&c);
        }
        if (!fitting.empty()) chain = fitting[rng.Below(fitting.size())];
        // Another chain while this one makes a copy collide with what is placed.
        for (int draw = 1; draw < kDraws && chain != nullptr; ++draw) {
          for (size_t i = 0; i < k; ++i) {
            const auto& poses = e.pairwise->poses;
            const uint32_t index = (*chain)[i] < poses.size() ? (*chain)[i] : 0;
            local[children[i]] = Place(local[m], nodes[m].scale, poses[index]);
          }
          if (!AnyCollision(nodes, local, placed, children)) break;
          chain = fitting[rng.Below(fitting.size())];
        }
      }
      for (size_t i = 0; i < k; ++i) {
        const auto& poses = e.pairwise->poses;
        for (int draw = 0; draw < (chain != nullptr ? 1 : kDraws); ++draw) {
          const uint32_t index =
              chain != nullptr && (*chain)[i] < poses.size()
                  ? (*chain)[i]
                  : static_cast<uint32_t>(rng.Below(poses.size()));  // < poses.size() < 2^32
          local[children[i]] = Place(local[m], nodes[m].scale, poses[index]);
          if (!AnyCollision(nodes, local, placed, absl::MakeConstSpan(&children[i], 1))) break;
        }
        placed.push_back(children[i]);
      }
      continue;
    }
    // Two or more distinct children: one hyper-prior for all of them.
    bool sampled = false;
    if (mode != HyperMode::kOff) {
      std::vector<std::string> models;
      models.reserve(children.size());
      for (int c : children) models.push_back(*nodes[c].model_id);
      priors::HyperKey key = priors::HyperKey::Make(parent_model, std::move(models));
      const int64_t start = env.NowMicros();
      absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> hyper = priors.GetHyper(key);
      counters.fetch_us += env.NowMicros() - start;
      if (!hyper.ok()) return hyper.status();
      if (*hyper != nullptr && !(*hyper)->priors.empty()) {
        const auto& relation = **hyper;
        // Children sorted by model id (stable) line up with the key's sorted secondaries.
        kids.assign(children.begin(), children.end());
        std::stable_sort(kids.begin(), kids.end(),
                         [&](int a, int b) { return *nodes[a].model_id < *nodes[b].model_id; });
        // Another hyper-prior while this one makes a child collide with what is placed.
        for (int draw = 0; draw < kDraws; ++draw) {
          const auto& choice = relation.priors[rng.Below(relation.priors.size())];
          if (choice.size() != key.secondaries.size()) {
            return absl::DataLossError(
                absl::StrFormat("hyper-relation '%s': a hyper-prior has %d of %d entries",
                                key.Encode(), choice.size(), key.secondaries.size()));
          }
          for (size_t j = 0; j < kids.size(); ++j) {
            const auto& poses = edge(kids[j]).pairwise->poses;
            if (choice[j] >= poses.size()) {
              return absl::DataLossError(absl::StrFormat(
                  "hyper-relation '%s': prior index %d out of range for '%s' (%d priors)",
                  key.Encode(), choice[j], key.secondaries[j], poses.size()));
            }
            local[kids[j]] = Place(local[m], nodes[m].scale, poses[choice[j]]);
          }
          if (!AnyCollision(nodes, local, placed, kids)) break;
        }
        placed.insert(placed.end(), kids.begin(), kids.end());
        ++counters.hyper_used;
        sampled = true;
      } else if (*hyper == nullptr && mode == HyperMode::kWait) {
        ++counters.hyper_missing;
        if (std::find(missing.begin(), missing.end(), key) == missing.end())
          missing.push_back(std::move(key));
      } else {
        // No hyper-relation fits these children together, or fallback mode: pairwise it is.
        ++counters.hyper_fallback;
      }
    }
    if (!sampled) {
      for (int c : children) {
        for (int draw = 0; draw < kDraws; ++draw) {
          local[c] = Place(local[m], nodes[m].scale, RandomPose(*edge(c).pairwise, rng));
          if (!AnyCollision(nodes, local, placed, absl::MakeConstSpan(&c, 1))) break;
        }
        placed.push_back(c);
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace hl::layout
