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
};

struct SampleCounters {
  int hyper_used = 0;
  int hyper_missing = 0;
  int hyper_fallback = 0;
  int64_t fetch_us = 0;  // time spent in PriorSource::GetHyper
};

// Fills `local[m]` for every member of `group` (root at the origin facing +Z): pattern chains for
// copies of one model, a hyper-relation for two or more distinct children, a pairwise prior for one
// child. `edge_of(parent, child model)` returns the fetched edge priors. Keys a kWait room waits
// for are appended to `missing`. Store errors pass through.
[[nodiscard]] absl::Status SampleGroup(const CoherentGroup& group, const Grouping& grouping,
                                       absl::Span<const SampleNode> nodes,
                                       const std::vector<EdgePriors>& edges,
                                       const priors::PriorSource& priors, HyperMode mode,
                                       base::Rng& rng, std::vector<scene::Transform>& local,
                                       std::vector<priors::HyperKey>& missing,
                                       SampleCounters& counters);

// Index into `edges` of (parent model, child model), -1 when absent.
int FindEdge(const std::vector<EdgePriors>& edges, absl::string_view parent_model,
             absl::string_view child_model);

}  // namespace hl::layout
