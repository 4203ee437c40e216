#include "core/layout/grouping.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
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
  constexpr size_t kMaxPoses = 256;
  const size_t k = std::min(priors.poses.size(), kMaxPoses);
  if (k == 0) return 0;
  // Each pose's cell (x bin, z bin, heading) packed into one integer that orders as the tuple
  // does: the bins offset by 2^27 in 28 bits each, the heading in the low 3. Bins are clamped to
  // +-2^26 (16,000 km), so that a neighbour's bin never carries into the next field.
  constexpr double kBinLimit = static_cast<double>(int64_t{1} << 26);
  constexpr int64_t kOffset = int64_t{1} << 27;
  constexpr int kXShift = 31, kZShift = 3;
  const auto bin = [&](double v) {
    double b = std::floor(v / 0.25);
    if (!(b >= -kBinLimit)) b = -kBinLimit;  // NaN too
    if (b > kBinLimit) b = kBinLimit;
    return static_cast<int64_t>(b) + kOffset;
  };
  std::array<int64_t, kMaxPoses> cells;
  for (size_t i = 0; i < k; ++i) {
    const priors::RelativePose& p = priors.poses[i];
    const int64_t turn = ((std::lround(p.theta / (geometry::kPi / 4)) % 8) + 8) % 8;
    cells[i] = (bin(p.x) << kXShift) | (bin(p.z) << kZShift) | turn;
  }
  std::sort(cells.begin(), cells.begin() + static_cast<ptrdiff_t>(k));
  // Distinct cells with their counts: learnt priors cluster, so there are far fewer than poses.
  std::array<int64_t, kMaxPoses> keys;
  std::array<size_t, kMaxPoses> counts;
  size_t distinct = 0;
  for (size_t i = 0; i < k; ++i) {
    if (distinct == 0 || keys[distinct - 1] != cells[i]) {
      keys[distinct] = cells[i];
      counts[distinct] = 0;
      ++distinct;
    }
    ++counts[distinct - 1];
  }
  const auto count_of = [&](int64_t key) -> size_t {
    const auto end = keys.begin() + static_cast<ptrdiff_t>(distinct);
    const auto it = std::lower_bound(keys.begin(), end, key);
    return it != end && *it == key ? counts[static_cast<size_t>(it - keys.begin())] : 0;
  };
  // A pose is in a dense spot when its cell and the 8 around it (same heading) hold >= 3 poses.
  size_t dense = 0;
  for (size_t c = 0; c < distinct; ++c) {
    size_t around = 0;
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dz = -1; dz <= 1; ++dz) {
        around += count_of(keys[c] + dx * (int64_t{1} << kXShift) + dz * (int64_t{1} << kZShift));
      }
    }
    if (around >= 3) dense += counts[c];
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
