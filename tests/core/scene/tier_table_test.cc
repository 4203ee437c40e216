// Category defaults for tiers (design 2): an explicit table of whole category names, never
// substrings.
#include <gtest/gtest.h>

#include "core/scene/scene.h"

namespace hl::scene {
namespace {

TEST(TierTableTest, WholeNamesNotSubstrings) {
  EXPECT_EQ(DefaultTierForCategory("tv_stand"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("TV Stand"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("tv"), Tier::kSurface);
  EXPECT_EQ(DefaultTierForCategory("television"), Tier::kSurface);
  EXPECT_EQ(DefaultTierForCategory("floor_lamp"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("Floor Lamp"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("table_lamp"), Tier::kSurface);
  EXPECT_EQ(DefaultTierForCategory("bookshelf"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("wall_cabinet_unknown"), Tier::kFloor);
  EXPECT_EQ(DefaultTierForCategory("matress"), Tier::kFloor);
}

TEST(TierTableTest, CeilingObjectsFrom3dFront) {
  EXPECT_EQ(DefaultTierForCategory("Lighting"), Tier::kCeiling);
  EXPECT_EQ(DefaultTierForCategory("Pendant Lamp"), Tier::kCeiling);
  EXPECT_EQ(DefaultTierForCategory("Ceiling Lamp"), Tier::kCeiling);
  EXPECT_EQ(DefaultTierForCategory("chandelier"), Tier::kCeiling);
}

TEST(TierTableTest, HungAndRugs) {
  EXPECT_EQ(DefaultTierForCategory("picture"), Tier::kWall);
  EXPECT_EQ(DefaultTierForCategory("wall_lamp"), Tier::kWall);
  EXPECT_EQ(DefaultTierForCategory("mirror"), Tier::kWall);
  EXPECT_EQ(DefaultTierForCategory("rug"), Tier::kRug);
  EXPECT_EQ(DefaultTierForCategory("Carpet"), Tier::kRug);
}

TEST(TierTableTest, NormalizeCategory) {
  EXPECT_EQ(NormalizeCategory("King-size Bed"), "king_size_bed");
  EXPECT_EQ(NormalizeCategory("  Lounge Chair / Cafe Chair "), "lounge_chair_cafe_chair");
  EXPECT_EQ(NormalizeCategory("TV_Stand"), "tv_stand");
}

}  // namespace
}  // namespace hl::scene
