// Coherent grouping (design 3.6, paper 5.1): objects -> a forest of coherent groups.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/base/random.h"
#include "core/priors/prior_types.h"

namespace hl::layout {

// One object as the grouping sees it.
struct GroupingNode {
  std::string model_id;
  std::string category;
  bool dominant = false;  // may lead a group (catalog flag)
  bool groupable = true;  // false for wall- and ceiling-tier objects: never grouped
  double area = 0;        // footprint area [m^2]: breaks ties between dominants
};

// A candidate edge parent -> child: the parent is dominant-capable and P(parent model, child model)
// exists. `capacity` = how many objects of the child's model the parent takes (the longest pattern
// chain; 1 without chains).
struct GroupingEdge {
  int parent = -1;
  int child = -1;
  uint32_t capacity = 1;
};

// A connected tree of the forest. `members` lists the root first, then breadth first, children in
// object order.
struct CoherentGroup {
  int root = -1;
  std::vector<int> members;
};

struct Grouping {
  std::vector<int> parent;                 // per object; -1 for roots
  std::vector<std::vector<int>> children;  // per object, ascending
  std::vector<CoherentGroup> groups;       // ordered by root index
  std::vector<int> group_of;               // per object
};

// How consistently P_ab places b: the share of its poses with at least 3 poses (itself included)
// in its 0.25 m cell and the 8 around it, with the same heading to pi/4. Relations a designer
// repeats (nightstands by the bed, chairs at the table, a TV stand across the coffee table) are
// near 1; two objects that merely share rooms (a wardrobe and a bed) are near 0. At most the first
// 256 poses are used. O(K log K), no allocation.
double PriorCoherence(const priors::PairwisePriors& priors);

// Assigns each secondary exactly one dominant, chosen with `rng` among the candidates with spare
// capacity, so that the result is a forest. Between two dominant-capable objects an edge is used
// only when their categories differ and the parent ranks higher (more candidate children, then
// larger footprint, then model id, then index), so two beds with priors for each other stay two
// groups while coffee table -> TV stand -> TV nests. Deterministic for a given rng state.
Grouping BuildCoherentGroups(absl::Span<const GroupingNode> nodes,
                             absl::Span<const GroupingEdge> edges, base::Rng& rng);

}  // namespace hl::layout
