#include "core/layout/sampling.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_format.h"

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

}  // namespace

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
                         std::vector<priors::HyperKey>& missing, SampleCounters& counters) {
  local[group.root] = scene::Transform{};
  std::vector<int> kids;
  for (int m : group.members) {  // breadth first: a parent is placed before its children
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
      }
      for (size_t i = 0; i < k; ++i) {
        const auto& poses = e.pairwise->poses;
        const uint32_t index =
            chain != nullptr && (*chain)[i] < poses.size()
                ? (*chain)[i]
                : static_cast<uint32_t>(rng.Below(poses.size()));  // < poses.size() < 2^32
        local[children[i]] = Place(local[m], nodes[m].scale, poses[index]);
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
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> hyper = priors.GetHyper(key);
      counters.fetch_us += std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::steady_clock::now() - start)
                               .count();
      if (!hyper.ok()) return hyper.status();
      if (*hyper != nullptr && !(*hyper)->priors.empty()) {
        const auto& relation = **hyper;
        const auto& choice = relation.priors[rng.Below(relation.priors.size())];
        if (choice.size() != key.secondaries.size()) {
          return absl::DataLossError(
              absl::StrFormat("hyper-relation '%s': a hyper-prior has %d of %d entries",
                              key.Encode(), choice.size(), key.secondaries.size()));
        }
        // Children sorted by model id (stable) line up with the key's sorted secondaries.
        kids.assign(children.begin(), children.end());
        std::stable_sort(kids.begin(), kids.end(),
                         [&](int a, int b) { return *nodes[a].model_id < *nodes[b].model_id; });
        for (size_t j = 0; j < kids.size(); ++j) {
          const auto& poses = edge(kids[j]).pairwise->poses;
          if (choice[j] >= poses.size()) {
            return absl::DataLossError(absl::StrFormat(
                "hyper-relation '%s': prior index %d out of range for '%s' (%d priors)",
                key.Encode(), choice[j], key.secondaries[j], poses.size()));
          }
          local[kids[j]] = Place(local[m], nodes[m].scale, poses[choice[j]]);
        }
        ++counters.hyper_used;
        sampled = true;
      } else if (*hyper != nullptr) {
        // Generated, but no hyper-prior fits these children together: pairwise it is.
        ++counters.hyper_fallback;
      } else if (mode == HyperMode::kWait) {
        ++counters.hyper_missing;
        if (std::find(missing.begin(), missing.end(), key) == missing.end())
          missing.push_back(std::move(key));
      } else {
        ++counters.hyper_fallback;
      }
    }
    if (!sampled) {
      for (int c : children)
        local[c] = Place(local[m], nodes[m].scale, RandomPose(*edge(c).pairwise, rng));
    }
  }
  return absl::OkStatus();
}

}  // namespace hl::layout
