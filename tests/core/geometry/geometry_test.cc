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
