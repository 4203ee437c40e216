#include "core/geometry/outline.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/core/geometry/grid_floors.h"

namespace hl::geometry {
namespace {

using ::testing::HasSubstr;

std::vector<std::array<Vec2, 3>> Square(Vec2 min, double side) {
  const Vec2 a = min, b = min + Vec2{side, 0}, c = min + Vec2{side, side}, d = min + Vec2{0, side};
  return {{a, b, c}, {a, c, d}};
}

void ExpectSameLoop(const std::vector<Vec2>& actual, const std::vector<Vec2>& expected,
                    double tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  const std::vector<Vec2> a = geometry_test::StartAtSmallest(actual);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].x, expected[i].x, tolerance) << "vertex " << i;
    EXPECT_NEAR(a[i].z, expected[i].z, tolerance) << "vertex " << i;
  }
}

TEST(UnionOutlineTest, RingOfTrianglesGivesItsOuterLoop) {
  // A 3 x 3 square with the middle cell missing (a hole): the outer loop is the answer.
  std::vector<std::array<Vec2, 3>> tris;
  for (int x = 0; x < 3; ++x) {
    for (int z = 0; z < 3; ++z) {
      if (x == 1 && z == 1) continue;
      for (const auto& t : Square({double(x), double(z)}, 1)) tris.push_back(t);
    }
  }
  absl::StatusOr<Polygon> p = UnionOutline(tris);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->vertices(), (std::vector<Vec2>{{0, 0}, {3, 0}, {3, 3}, {0, 3}}));
}

TEST(UnionOutlineTest, ClockwiseTrianglesAndDegenerateOnesAreHandled) {
  std::vector<std::array<Vec2, 3>> tris = {{Vec2{0, 0}, Vec2{0, 2}, Vec2{2, 2}},   // clockwise
                                           {Vec2{0, 0}, Vec2{2, 2}, Vec2{2, 0}},   // clockwise
                                           {Vec2{0, 0}, Vec2{1, 1}, Vec2{2, 2}}};  // zero area
  absl::StatusOr<Polygon> p = UnionOutline(tris);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_NEAR(p->SignedArea(), 4.0, 1e-12);
}

TEST(UnionOutlineTest, NoTriangleWithAreaIsAnError) {
  EXPECT_THAT(std::string(UnionOutline({}).status().message()),
              HasSubstr("no non-degenerate triangle"));
  const std::vector<std::array<Vec2, 3>> sliver = {{Vec2{0, 0}, Vec2{1, 0}, Vec2{2, 1e-9}}};
  EXPECT_EQ(UnionOutline(sliver).status().code(), absl::StatusCode::kInvalidArgument);
}

// Coordinates whose grid cells would overflow 64-bit arithmetic, and ones not finite, are an
// error naming the triangle, not undefined behaviour; the largest allowed still works.
TEST(UnionOutlineTest, VerticesTooFarOrNotFiniteAreAnError) {
  const double reach = std::ldexp(1e-4, 30);  // the default weld's
  EXPECT_TRUE(UnionOutline(Square({reach - 2, reach - 2}, 1)).ok());
  for (const double far : {reach * 1.01, 1e20, 1e300, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    std::vector<std::array<Vec2, 3>> tris = Square({0, 0}, 1);
    tris.push_back({Vec2{0, 0}, Vec2{far, 0}, Vec2{0, 1}});
    const absl::StatusOr<Polygon> p = UnionOutline(tris);
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << far;
    EXPECT_THAT(std::string(p.status().message()), HasSubstr("triangle 2: vertex")) << far;
  }
  EXPECT_EQ(UnionOutline(Square({0, 0}, 1), 0).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(UnionOutlineTest, DisconnectedPiecesGiveTheLargest) {
  std::vector<std::array<Vec2, 3>> tris = Square({0, 0}, 1);
  for (const auto& t : Square({5, 0}, 2)) tris.push_back(t);
  absl::StatusOr<Polygon> p = UnionOutline(tris);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->vertices(), (std::vector<Vec2>{{5, 0}, {7, 0}, {7, 2}, {5, 2}}));
}

TEST(UnionOutlineTest, StartsAtTheEdgeBetweenTheFirstListedVertices) {
  // Listed (2, 2), (0, 2), (0, 0), (2, 0): the boundary edge between the first two listed runs
  // counter-clockwise from (2, 2).
  const std::vector<std::array<Vec2, 3>> tris = {{Vec2{2, 2}, Vec2{0, 2}, Vec2{0, 0}},
                                                 {Vec2{2, 2}, Vec2{0, 0}, Vec2{2, 0}}};
  absl::StatusOr<Polygon> p = UnionOutline(tris);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->vertices(), (std::vector<Vec2>{{2, 2}, {0, 2}, {0, 0}, {2, 0}}));
}

TEST(UnionOutlineTest, WeldsNearVerticesAndClosesTJunctions) {
  // The L-shaped floor of two meshes: the second lists the shared corners 1e-6 m off and has a
  // vertex at (1, 2) on the first mesh's edge (0, 2) - (2, 2).
  const Vec2 a[] = {{0, 0}, {2, 0}, {4, 0}, {4, 2}, {2, 2}, {0, 2}};
  const Vec2 b[] = {{0.000001, 2}, {1, 2}, {2.000001, 2.000001}, {2, 4}, {0, 4}};
  const std::vector<std::array<Vec2, 3>> tris = {
      {a[0], a[1], a[4]}, {a[0], a[4], a[5]}, {a[1], a[2], a[3]}, {a[1], a[3], a[4]},
      {b[0], b[1], b[4]}, {b[1], b[2], b[3]}, {b[1], b[3], b[4]}};
  absl::StatusOr<Polygon> p = UnionOutline(tris);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->vertices(), (std::vector<Vec2>{{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}));
}

TEST(UnionOutlineTest, RandomGridFloorsGiveTheirOutline) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int cells = 1 + trial % 120;
    // Every third floor turned by a random angle: its T-junctions are then off by rounding.
    const double theta =
        trial % 3 == 0 ? std::uniform_real_distribution<double>(-kPi, kPi)(rng) : 0.0;
    const geometry_test::GridFloor floor =
        geometry_test::RandomGridFloor(rng, cells, 0.5, {3.25, -1.5}, theta);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << ", " << cells << " cells");
    absl::StatusOr<Polygon> p = UnionOutline(floor.triangles);
    ASSERT_TRUE(p.ok()) << p.status();
    ExpectSameLoop(p->vertices(), floor.outline, 1e-9);
    EXPECT_NEAR(p->Area(), cells * 0.25, 1e-9);
  }
}

}  // namespace
}  // namespace hl::geometry
