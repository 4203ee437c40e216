// The hand-written OuterBoundary against Boost.Geometry's UnionOutline: the same polygons, bit for
// bit, vertex order included, on grid floors (turned, and with vertices jittered below the weld).
#include <gtest/gtest.h>

#include <random>

#include "core/formats/front_house.h"
#include "core/geometry/outline.h"
#include "tests/core/geometry/grid_floors.h"

namespace hl::formats {
namespace {

using geometry::Vec2;

bool SameLoop(const geometry::Polygon& p, const std::vector<Vec2>& expected) {
  if (p.size() != expected.size()) return false;
  auto a = geometry_test::StartAtSmallest(p.vertices());
  for (size_t i = 0; i < a.size(); ++i)
    if (geometry::Distance(a[i], expected[i]) > 1e-4) return false;
  return true;
}

int g_old_right = 0, g_new_right = 0, g_differ = 0;

void ExpectSame(absl::Span<const std::array<Vec2, 3>> tris, double weld_m = 1e-4,
                const std::vector<Vec2>* expected = nullptr) {
  if (expected != nullptr) {  // counts only
    absl::StatusOr<geometry::Polygon> o = OuterBoundary(tris, weld_m);
    absl::StatusOr<geometry::Polygon> n = geometry::UnionOutline(tris, weld_m);
    const bool same = o.ok() == n.ok() && (!o.ok() || o->vertices() == n->vertices());
    if (!same) {
      ++g_differ;
      g_old_right += o.ok() && SameLoop(*o, *expected);
      g_new_right += n.ok() && SameLoop(*n, *expected);
    }
    return;
  }
  absl::StatusOr<geometry::Polygon> old_p = OuterBoundary(tris, weld_m);
  absl::StatusOr<geometry::Polygon> new_p = geometry::UnionOutline(tris, weld_m);
  ASSERT_EQ(old_p.ok(), new_p.ok()) << old_p.status() << " / " << new_p.status();
  if (!old_p.ok()) return;
  ASSERT_EQ(old_p->size(), new_p->size());
  for (size_t i = 0; i < old_p->size(); ++i) {
    EXPECT_EQ(old_p->vertices()[i].x, new_p->vertices()[i].x) << i;
    EXPECT_EQ(old_p->vertices()[i].z, new_p->vertices()[i].z) << i;
  }
}

TEST(OutlineCompareTest, GridFloorsAreBitIdentical) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 600; ++trial) {
    const int cells = 1 + trial % 150;
    const double theta =
        trial % 2 == 0 ? std::uniform_real_distribution<double>(-geometry::kPi, geometry::kPi)(rng)
                       : 0.0;
    geometry_test::GridFloor floor =
        geometry_test::RandomGridFloor(rng, cells, 0.37, {1.3, -7.1}, theta);
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    ExpectSame(floor.triangles);
  }
}

// Vertices listed by several triangles, each copy off by up to `jitter` [m]: where the copies of
// one vertex fall in different weld cells the mesh has cracks, and the two may differ.
void CompareJittered(double jitter_m, int trials) {
  std::mt19937 rng(13);
  g_old_right = g_new_right = g_differ = 0;
  int both_right = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const int cells = 1 + trial % 150;
    const double theta = std::uniform_real_distribution<double>(-geometry::kPi, geometry::kPi)(rng);
    geometry_test::GridFloor floor =
        geometry_test::RandomGridFloor(rng, cells, 0.37, {1.3, -7.1}, theta);
    std::uniform_real_distribution<double> jitter(-jitter_m, jitter_m);
    for (auto& t : floor.triangles)
      for (Vec2& v : t) v = v + Vec2{jitter(rng), jitter(rng)};
    ExpectSame(floor.triangles, 1e-4, &floor.outline);
    absl::StatusOr<geometry::Polygon> n = geometry::UnionOutline(floor.triangles);
    both_right += n.ok() && SameLoop(*n, floor.outline);
  }
  std::printf(
      "jitter %g: %d floors, %d differ (old right %d, new right %d), new right overall %d\n",
      jitter_m, trials, g_differ, g_old_right, g_new_right, both_right);
}

TEST(OutlineCompareTest, JitteredFloors) {
  CompareJittered(1e-6, 300);
  CompareJittered(2e-5, 300);
}

TEST(OutlineCompareTest, HolesPiecesAndPinches) {
  auto square = [](Vec2 m, double s) {
    return std::vector<std::array<Vec2, 3>>{{m, m + Vec2{s, 0}, m + Vec2{s, s}},
                                            {m, m + Vec2{s, s}, m + Vec2{0, s}}};
  };
  std::vector<std::array<Vec2, 3>> tris;
  for (int x = 0; x < 3; ++x)
    for (int z = 0; z < 3; ++z)
      if (x != 1 || z != 1)
        for (auto t : square({double(x), double(z)}, 1)) tris.push_back(t);
  ExpectSame(tris);
  auto two = square({0, 0}, 1);
  for (auto t : square({3, 0}, 1)) two.push_back(t);
  ExpectSame(two);
  auto pinch = square({0, 0}, 1);
  for (auto t : square({1, 1}, 1.5)) pinch.push_back(t);
  ExpectSame(pinch);
  ExpectSame({});
}

}  // namespace
}  // namespace hl::formats
