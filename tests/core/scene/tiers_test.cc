// Tiers from the data (design 2): what placed instances show.
#include "core/scene/tiers.h"

#include <gtest/gtest.h>

namespace hl::scene {
namespace {

Model Box(const std::string& id, const std::string& category, double w, double h, double d,
          Tier tier) {
  return {id, category, {{-w / 2, 0, -d / 2}, {w / 2, h, d / 2}}, tier, false};
}

Object At(const std::string& id, const std::string& model, double x, double y, double z) {
  Object o;
  o.id = id;
  o.model_id = model;
  o.transform = {x, y, z, 0};
  return o;
}

TEST(TiersFromRoomsTest, SupportsHeightsAndWallsShowTheTier) {
  ModelCatalog catalog;
  // Every category default is wrong on purpose: the data decides.
  catalog.Add(Box("desk", "desk", 1.2, 0.75, 0.6, Tier::kFloor));
  catalog.Add(Box("lamp", "lamp", 0.2, 0.4, 0.2, Tier::kFloor));
  catalog.Add(Box("pendant", "Lighting", 0.6, 0.5, 0.6, Tier::kFloor));
  catalog.Add(Box("shelf", "shelving", 0.9, 0.3, 0.25, Tier::kFloor));
  catalog.Add(Box("stand", "tv_stand", 1.6, 0.5, 0.45, Tier::kSurface));
  catalog.Add(Box("mat", "mat", 1.6, 0.01, 1.2, Tier::kFloor));
  Room room;
  room.id = "r";
  room.height = 2.8;
  room.shape = geometry::Polygon({{0, 0}, {4, 0}, {4, 4}, {0, 4}});
  room.objects = {At("d", "desk", 1, 0, 1),      At("l", "lamp", 1.2, 0.75, 1.1),
                  At("p", "pendant", 2, 2.3, 2), At("s", "shelf", 2, 1.4, 0.125),
                  At("t", "stand", 3, 0, 3.7),   At("m", "mat", 2, 0, 2)};
  const auto tiers = TiersFromRooms({&room}, catalog);
  const std::vector<std::pair<std::string, Tier>> expected = {
      {"desk", Tier::kFloor},      {"lamp", Tier::kSurface}, {"mat", Tier::kRug},
      {"pendant", Tier::kCeiling}, {"shelf", Tier::kWall},   {"stand", Tier::kFloor}};
  EXPECT_EQ(tiers, expected);
}

}  // namespace
}  // namespace hl::scene
