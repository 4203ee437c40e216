// Tiers from the data (design 2): what placed instances show.
#include "core/scene/tiers.h"

#include <gtest/gtest.h>

#include "tests/testing/scene_builders.h"

namespace hl::scene {
namespace {

using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;

TEST(TiersFromRoomsTest, SupportsHeightsAndWallsShowTheTier) {
  ModelCatalog catalog;
  // Every category default is wrong on purpose: the data decides.
  catalog.Add(MakeModel("desk", "desk", {1.2, 0.75, 0.6}));
  catalog.Add(MakeModel("lamp", "lamp", {0.2, 0.4, 0.2}));
  catalog.Add(MakeModel("pendant", "Lighting", {0.6, 0.5, 0.6}));
  catalog.Add(MakeModel("shelf", "shelving", {0.9, 0.3, 0.25}));
  catalog.Add(MakeModel("stand", "tv_stand", {1.6, 0.5, 0.45}, Tier::kSurface));
  catalog.Add(MakeModel("mat", "mat", {1.6, 0.01, 1.2}));
  Room room = RectRoom("r", 4, 4);
  room.height = 2.8;
  // At (x, z), unturned, at height y: MakeObject(id, model, x, z, theta, y).
  room.objects = {MakeObject("d", "desk", 1, 1),
                  MakeObject("l", "lamp", 1.2, 1.1, 0, 0.75),
                  MakeObject("p", "pendant", 2, 2, 0, 2.3),
                  MakeObject("s", "shelf", 2, 0.125, 0, 1.4),
                  MakeObject("t", "stand", 3, 3.7),
                  MakeObject("m", "mat", 2, 2)};
  const auto tiers = TiersFromRooms({&room}, catalog);
  const std::vector<std::pair<std::string, Tier>> expected = {
      {"desk", Tier::kFloor},      {"lamp", Tier::kSurface}, {"mat", Tier::kRug},
      {"pendant", Tier::kCeiling}, {"shelf", Tier::kWall},   {"stand", Tier::kFloor}};
  EXPECT_EQ(tiers, expected);
}

}  // namespace
}  // namespace hl::scene
