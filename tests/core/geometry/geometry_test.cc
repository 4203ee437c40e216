#include "core/geometry/geometry.h"

#include <gtest/gtest.h>

namespace hl::geometry {
namespace {

// An L-shaped room: 4 x 4 with the top-right 2 x 2 quadrant removed.
Polygon LShape() { return Polygon({{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}); }

TEST(RotateTest, FollowsThreeJsRotationY) {
  const Vec2 r = Rotate({1, 0}, kPi / 2);
  EXPECT_NEAR(r.x, 0, 1e-12);
  EXPECT_NEAR(r.z, -1, 1e-12);
}

// The unit quaternion of a rotation by `angle` [rad] about the unit `axis`.
Quaternion AboutAxis(Vec3 axis, double angle) {
  const double s = std::sin(angle / 2);
  return {axis.x * s, axis.y * s, axis.z * s, std::cos(angle / 2)};
}

// The overloads that take a box's axes give the bits of those that compute them: layouts do not
// change with the path a test takes.
TEST(ObbAxesTest, OverloadsWithAxesGiveTheSameBits) {
  const Polygon room({{0, 0}, {5, 0}, {5, 3}, {2, 3}, {2, 4}, {0, 4}});
  for (int i = -40; i <= 40; ++i) {
    const double theta = i * 0.0837 + (i % 4) * kPi / 2;
    const Obb a{{1.0 + 0.05 * i, 1.5}, {0.6, 0.3}, theta};
    const Obb b{{1.4, 1.7 - 0.01 * i}, {0.4, 0.5}, -0.7 * theta};
    const ObbAxes ax = a.Axes(), bx = b.Axes();
    EXPECT_EQ(ax[0], a.AxisX());
    EXPECT_EQ(ax[1], a.AxisZ());
    const Aabb2 bounds = a.Bounds(), with = a.Bounds(ax);
    EXPECT_EQ(bounds.min, with.min);
    EXPECT_EQ(bounds.max, with.max);
    EXPECT_EQ(a.Corners(), a.Corners(ax));
    for (double clearance : {0.0, 0.05, 0.32}) {
      EXPECT_EQ(Overlaps(a, b, clearance), Overlaps(a, ax, b, bx, clearance)) << i;
    }
    EXPECT_EQ(Contains(room, a), Contains(room, a, ax)) << i;
  }
}

TEST(QuaternionTest, RotationAboutYAgreesWithTheFloorRotation) {
  for (double a : {0.0, 0.4, kPi / 2, -2.0, 3.0}) {
    const Quaternion q = AboutAxis({0, 1, 0}, a);
    const Vec3 r = Rotate(Vec3{0.3, 1.5, -2.0}, q);
    const Vec2 expected = Rotate(Vec2{0.3, -2.0}, a);
    EXPECT_NEAR(r.x, expected.x, 1e-12);
    EXPECT_NEAR(r.y, 1.5, 1e-12);
    EXPECT_NEAR(r.z, expected.z, 1e-12);
  }
}

TEST(QuaternionTest, RotatesAboutOtherAxesAndKeepsLength) {
  // A quarter turn about +X takes +Y to +Z (right-handed).
  const Vec3 r = Rotate(Vec3{0, 1, 0}, AboutAxis({1, 0, 0}, kPi / 2));
  EXPECT_NEAR(r.x, 0, 1e-12);
  EXPECT_NEAR(r.y, 0, 1e-12);
  EXPECT_NEAR(r.z, 1, 1e-12);
  const Quaternion identity;
  EXPECT_EQ(Rotate(Vec3{1, 2, 3}, identity), (Vec3{1, 2, 3}));
}

TEST(QuaternionTest, YawOfARotationAboutYIsItsAngle) {
  for (double a : {0.0, 0.4, 1.5, -2.0, 3.0}) {
    EXPECT_NEAR(YawFromQuaternion(AboutAxis({0, 1, 0}, a)), a, 1e-12);
  }
  EXPECT_NEAR(YawFromQuaternion(AboutAxis({0, 1, 0}, 3 * kPi / 2)), -kPi / 2, 1e-12);
}

TEST(QuaternionTest, YawIgnoresTiltAboutTheLocalXAxis) {
  // Tilt about local x first, then turn by 0.7 about Y: the local x axis still lies in the floor.
  const Quaternion tilt = AboutAxis({1, 0, 0}, 0.3), turn = AboutAxis({0, 1, 0}, 0.7);
  const Quaternion q{turn.w * tilt.x + turn.x * tilt.w + turn.y * tilt.z - turn.z * tilt.y,
                     turn.w * tilt.y - turn.x * tilt.z + turn.y * tilt.w + turn.z * tilt.x,
                     turn.w * tilt.z + turn.x * tilt.y - turn.y * tilt.x + turn.z * tilt.w,
                     turn.w * tilt.w - turn.x * tilt.x - turn.y * tilt.y - turn.z * tilt.z};
  EXPECT_NEAR(YawFromQuaternion(q), 0.7, 1e-12);
}

TEST(WrapAngleTest, WrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
}

TEST(PolygonTest, AreaAndValidityOfLShape) {
  EXPECT_DOUBLE_EQ(LShape().Area(), 12.0);
  EXPECT_TRUE(LShape().Validate().ok());
}

TEST(PolygonTest, RejectsSelfIntersectionAndDegenerateEdges) {
  const Polygon bowtie({{0, 0}, {2, 2}, {2, 0}, {0, 2}});
  EXPECT_EQ(bowtie.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bowtie.Validate().message().find("crosses itself"), std::string::npos);
  const Polygon repeated({{0, 0}, {1, 0}, {1, 0}, {1, 1}});
  EXPECT_NE(repeated.Validate().message().find("zero length"), std::string::npos);
  const Polygon nan({{0, 0}, {1, 0}, {std::nan(""), 1}});
  EXPECT_FALSE(nan.Validate().ok());
}

TEST(ContainmentTest, BoxInsideLShapedRoomButNotAcrossReflexCorner) {
  const Polygon room = LShape();
  EXPECT_TRUE(Contains(room, Obb{{1, 1}, {0.5, 0.5}, 0}));
  EXPECT_TRUE(Contains(room, Obb{{1, 3}, {0.9, 0.9}, 0}));
  // All four corners are inside the L but the box covers the removed quadrant's corner.
  EXPECT_FALSE(Contains(room, Obb{{2.2, 2.2}, {0.5, 0.5}, 0}));
  EXPECT_FALSE(Contains(room, Obb{{3, 3}, {0.5, 0.5}, 0}));
  EXPECT_GT(AreaOutside(room, Obb{{2.5, 2.5}, {0.5, 0.5}, 0}), 0.2);
  EXPECT_NEAR(AreaOutside(room, Obb{{1, 1}, {0.5, 0.5}, 0}), 0, 1e-12);
}

TEST(ContainmentTest, RotatedBoxNearWall) {
  const Polygon room({{0, 0}, {4, 0}, {4, 4}, {0, 4}});
  // A 1 x 1 box rotated 45 degrees reaches 0.707 from its centre.
  EXPECT_TRUE(Contains(room, Obb{{0.75, 2}, {0.5, 0.5}, kPi / 4}));
  EXPECT_FALSE(Contains(room, Obb{{0.6, 2}, {0.5, 0.5}, kPi / 4}));
}

// On a polygon of many short edges (where Contains skips the edges far from the point or box):
// points on an edge or within 1e-9 of it are inside, points 1e-3 past it are not, and a box is
// contained exactly when it keeps clear of every edge, whichever edge it nears.
TEST(ContainmentTest, ManyShortEdgesAnswerAsEachEdgeSays) {
  std::vector<Vec2> zigzag;
  constexpr int kVertices = 400;
  for (int i = 0; i < kVertices; ++i) {
    const double a = 2 * kPi * i / kVertices, r = i % 2 == 0 ? 4.0 : 3.9;
    zigzag.push_back({r * std::cos(a), r * std::sin(a)});
  }
  const Polygon room(zigzag);
  ASSERT_TRUE(room.Validate().ok());
  int contained = 0, boxes = 0;
  for (size_t i = 0; i < room.size(); i += 7) {
    const Vec2 a = room.EdgeStart(i), b = room.EdgeEnd(i);
    const Vec2 mid = (a + b) * 0.5;
    const Vec2 out = room.InwardNormal(i) * -1.0;
    EXPECT_TRUE(Contains(room, a)) << i;
    EXPECT_TRUE(Contains(room, mid)) << i;
    EXPECT_TRUE(Contains(room, mid + out * 5e-10)) << i;
    EXPECT_FALSE(Contains(room, mid + out * 1e-3)) << i;
    // A box 0.1 m square from 1 mm to 15 cm inside the edge's midpoint, turned along it: inside
    // the polygon only where the zigzag leaves it room, as the area test (which clips against
    // every edge) says.
    const Vec2 in = room.InwardNormal(i);
    const double theta = std::atan2(in.x, in.z);
    for (double depth : {0.051, 0.1, 0.12, 0.2}) {
      const Obb box{mid + in * depth, {0.05, 0.05}, theta};
      EXPECT_EQ(Contains(room, box), AreaOutside(room, box) < 1e-12) << i << " " << depth;
      // A negative tolerance asks for the box grown by as much.
      Obb grown = box;
      grown.half = grown.half + Vec2{0.01, 0.01};
      EXPECT_EQ(Contains(room, box, -0.01), AreaOutside(room, grown) < 1e-12) << i << " " << depth;
      contained += Contains(room, box) ? 1 : 0;
      ++boxes;
    }
  }
  EXPECT_GT(contained, 0);
  EXPECT_LT(contained, boxes);
  EXPECT_TRUE(Contains(room, Obb{{0, 0}, {2.5, 2.5}, 0.3}));
  EXPECT_FALSE(Contains(room, Obb{{0, 0}, {2.9, 2.9}, 0}));  // its corners reach 4.1 m out
}

TEST(OverlapTest, RotatedBoxesSeparatingAxis) {
  const Obb a{{0, 0}, {1, 0.1}, 0};
  const Obb b{{0.95, 0}, {1, 0.1}, kPi / 2};  // vertical bar crossing a's right end
  EXPECT_TRUE(Overlaps(a, b));
  const Obb c{{0, 0.5}, {0.3, 0.3}, kPi / 4};  // diamond whose tip reaches z = 0.076
  EXPECT_TRUE(Overlaps(a, c));
  const Obb d{{0, 0.6}, {0.3, 0.3}, kPi / 4};  // tip at z = 0.176: clear of a's top at 0.1
  EXPECT_FALSE(Overlaps(a, d));
}

TEST(OverlapTest, ClearanceTurnsNearMissIntoOverlap) {
  const Obb a{{0, 0}, {0.5, 0.5}, 0};
  const Obb b{{1.04, 0}, {0.5, 0.5}, 0};  // 4 cm gap
  EXPECT_FALSE(Overlaps(a, b));
  EXPECT_FALSE(Overlaps(a, b, 0.03));
  EXPECT_TRUE(Overlaps(a, b, 0.05));
  const Obb touching{{1.0, 0}, {0.5, 0.5}, 0};
  EXPECT_FALSE(Overlaps(a, touching));
}

TEST(OverlapTest, OverlapAreaOfRotatedSquares) {
  const Obb a{{0, 0}, {0.5, 0.5}, 0};
  EXPECT_NEAR(OverlapArea(a, a), 1.0, 1e-12);
  EXPECT_NEAR(OverlapArea(a, Obb{{0.5, 0}, {0.5, 0.5}, 0}), 0.5, 1e-12);
  // A unit square and the same rotated by 45 degrees: an octagon of area 2(sqrt2 - 1).
  EXPECT_NEAR(OverlapArea(a, Obb{{0, 0}, {0.5, 0.5}, kPi / 4}), 2 * (std::sqrt(2.0) - 1), 1e-9);
}

TEST(PolygonOverlapTest, BoxAgainstPolygonWithClearance) {
  const Polygon block({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  EXPECT_FALSE(Overlaps(block, Obb{{1.6, 0.5}, {0.5, 0.5}, 0}));
  EXPECT_TRUE(Overlaps(block, Obb{{1.6, 0.5}, {0.5, 0.5}, 0}, 0.2));
}

}  // namespace
}  // namespace hl::geometry
