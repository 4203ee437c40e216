// In-group sampling (design 3.7, paper 5.1): relative transforms of a coherent group's members.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/base/random.h"
#include "core/layout/engine.h"
#include "core/layout/grouping.h"
#include "core/priors/prior_source.h"
#include "core/scene/scene.h"

namespace hl::layout {

// The priors of one parent -> child-model edge, fetched once per room.
struct EdgePriors {
  std::string parent_model;
  std::string child_model;
  std::shared_ptr<const priors::PairwisePriors> pairwise;  // non-null, non-empty poses
  std::shared_ptr<const priors::PatternChains> chains;     // may be null
  bool coherent = true;  // PriorCoherence >= LayoutOptions::min_coherence: used for grouping
};

// What the sampler needs per object.
struct SampleNode {
  const std::string* model_id = nullptr;
  scene::Vec3 scale{1, 1, 1};
  // With a box, a draw that makes the object collide with a member placed before it
  // (MembersCollide) is drawn again, a few times: priors learnt from noisy data hold such poses.
  const scene::Aabb3* bbox = nullptr;
  scene::Tier tier = scene::Tier::kFloor;
  bool seat = false;     // a chair, stool or seat: may tuck under a support
  bool support = false;  // a table or desk
};

struct SampleCounters {
  int hyper_used = 0;
  int hyper_missing = 0;
  int hyper_fallback = 0;
  int64_t fetch_us = 0;  // time spent in PriorSource::GetHyper [us]
};

// Fills `local[m]` for every member of `group` (root at the origin facing +Z): pattern chains for
// copies of one model, a hyper-relation for two or more distinct children, a pairwise prior for one
// child. `edge_of(parent, child model)` returns the fetched edge priors. Keys a kWait room waits
// for are appended to `missing`. `env`'s clock times the hyper-relation fetches
// (SampleCounters::fetch_us). Store errors pass through.
[[nodiscard]] absl::Status SampleGroup(const CoherentGroup& group, const Grouping& grouping,
                                       absl::Span<const SampleNode> nodes,
                                       const std::vector<EdgePriors>& edges,
                                       const priors::PriorSource& priors, HyperMode mode,
                                       base::Rng& rng, std::vector<scene::Transform>& local,
                                       std::vector<priors::HyperKey>& missing, base::Env& env,
                                       SampleCounters& counters);

// True when member `a` at `local[a]` collides with member `b` at `local[b]` (design 7's rule:
// rugs, wall and ceiling objects never; footprints overlapping by more than 1e-3 m^2 and heights
// by more than 2 cm; a seat under a table or desk, or under an object standing 0.3 m or more above
// the floor, apart). False when either has no box.
bool MembersCollide(absl::Span<const SampleNode> nodes, const std::vector<scene::Transform>& local,
                    int a, int b);

// Index into `edges` of (parent model, child model), -1 when absent.
int FindEdge(const std::vector<EdgePriors>& edges, absl::string_view parent_model,
             absl::string_view child_model);

}  // namespace hl::layout
