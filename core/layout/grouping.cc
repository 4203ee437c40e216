#include "core/layout/grouping.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "absl/strings/ascii.h"

namespace hl::layout {
namespace {

// Strict total order among dominant-capable objects: an edge between two of them must point down
// it.
bool RanksAbove(absl::Span<const GroupingNode> nodes, const std::vector<int>& degree, int a,
                int b) {
  const auto key = [&](int i) {
    return std::make_tuple(degree[i], nodes[i].area, nodes[i].model_id, -i);
  };
  return key(a) > key(b);
}

}  // namespace

double PriorCoherence(const priors::PairwisePriors& priors) {
  const size_t k = std::min<size_t>(priors.poses.size(), 256);
  if (k == 0) return 0;
  using Cell = std::tuple<int64_t, int64_t, int64_t>;  // (x, z, theta) bins
  std::vector<Cell> cells(k);
  for (size_t i = 0; i < k; ++i) {
    const priors::RelativePose& p = priors.poses[i];
    const int64_t turn = std::lround(p.theta / (geometry::kPi / 4));
    cells[i] = {static_cast<int64_t>(std::floor(p.x / 0.25)),
                static_cast<int64_t>(std::floor(p.z / 0.25)), ((turn % 8) + 8) % 8};
  }
  std::sort(cells.begin(), cells.end());
  // Distinct cells with their counts: learnt priors cluster, so there are far fewer than poses.
  std::vector<std::pair<Cell, size_t>> counts;
  for (const Cell& c : cells) {
    if (counts.empty() || counts.back().first != c) counts.push_back({c, 0});
    ++counts.back().second;
  }
  // A pose is in a dense spot when its cell and the 8 around it (same heading) hold >= 3 poses.
  size_t dense = 0;
  for (const auto& [c, count] : counts) {
    size_t around = 0;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dz = -1; dz <= 1; ++dz) {
        const Cell n{std::get<0>(c) + dx, std::get<1>(c) + dz, std::get<2>(c)};
        const auto it = std::lower_bound(
            counts.begin(), counts.end(), n,
            [](const std::pair<Cell, size_t>& e, const Cell& key) { return e.first < key; });
        if (it != counts.end() && it->first == n) around += it->second;
      }
    }
    if (around >= 3) dense += count;
  }
  return static_cast<double>(dense) / static_cast<double>(k);
}

Grouping BuildCoherentGroups(absl::Span<const GroupingNode> nodes,
                             absl::Span<const GroupingEdge> edges, base::Rng& rng) {
  const int n = static_cast<int>(nodes.size());
  Grouping g;
  g.parent.assign(n, -1);
  g.children.assign(n, {});
  g.group_of.assign(n, -1);

  // Candidate children per parent (distinct objects), the dominants' rank.
  std::vector<int> degree(n, 0);
  for (const GroupingEdge& e : edges) {
    if (e.parent >= 0 && e.parent < n && e.child >= 0 && e.child < n && e.parent != e.child) {
      ++degree[e.parent];
    }
  }
  std::vector<std::string> lower_category(n);
  for (int i = 0; i < n; ++i) lower_category[i] = absl::AsciiStrToLower(nodes[i].category);

  // Usable edges grouped by child, in input order.
  std::vector<std::vector<const GroupingEdge*>> by_child(n);
  for (const GroupingEdge& e : edges) {
    if (e.parent < 0 || e.parent >= n || e.child < 0 || e.child >= n || e.parent == e.child)
      continue;
    const GroupingNode& p = nodes[e.parent];
    const GroupingNode& c = nodes[e.child];
    if (!p.dominant || !p.groupable || !c.groupable || e.capacity == 0) continue;
    if (c.dominant) {
      if (p.model_id == c.model_id) continue;
      if (!lower_category[e.parent].empty() && lower_category[e.parent] == lower_category[e.child])
        continue;
      if (!RanksAbove(nodes, degree, e.parent, e.child)) continue;
    }
    by_child[e.child].push_back(&e);
  }
  for (auto& list : by_child) {
    std::sort(list.begin(), list.end(),
              [](const GroupingEdge* a, const GroupingEdge* b) { return a->parent < b->parent; });
  }

  // Objects taken by each (parent, child model): capacity bookkeeping.
  std::vector<std::vector<std::pair<const std::string*, uint32_t>>> used(n);
  auto used_count = [&](int parent, const std::string& model) -> uint32_t& {
    for (auto& [m, count] : used[parent]) {
      if (*m == model) return count;
    }
    used[parent].push_back({&model, 0});
    return used[parent].back().second;
  };

  std::vector<int> spare;
  for (int c = 0; c < n; ++c) {
    spare.clear();
    for (const GroupingEdge* e : by_child[c]) {
      if (used_count(e->parent, nodes[c].model_id) < e->capacity) spare.push_back(e->parent);
    }
    if (spare.empty()) continue;
    const int p = spare[rng.Below(spare.size())];
    ++used_count(p, nodes[c].model_id);
    g.parent[c] = p;
  }
  for (int c = 0; c < n; ++c) {
    if (g.parent[c] >= 0) g.children[g.parent[c]].push_back(c);
  }
  for (int r = 0; r < n; ++r) {
    if (g.parent[r] >= 0) continue;
    CoherentGroup group;
    group.root = r;
    group.members.push_back(r);
    for (size_t k = 0; k < group.members.size(); ++k) {
      for (int c : g.children[group.members[k]]) group.members.push_back(c);
    }
    const int id = static_cast<int>(g.groups.size());
    for (int m : group.members) g.group_of[m] = id;
    g.groups.push_back(std::move(group));
  }
  return g;
}

}  // namespace hl::layout
