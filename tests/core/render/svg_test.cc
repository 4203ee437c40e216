#include "core/render/svg.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/testing/scene_builders.h"

namespace hl::render {
namespace {

using ::hl::testing::Door;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;
using ::testing::HasSubstr;

TEST(SvgTest, DrawsRoomOpeningsClearancesGroupsAndLabels) {
  scene::Room room = RectRoom("r<1>", 3, 2);
  room.openings = {Door("d", 1, -0.05, 2, 0.05)};
  for (const char* id : {"a", "b", "c"}) {
    room.objects.push_back(MakeObject(id, std::string("model_") + id));
  }
  scene::RoomLayout layout;
  const scene::Aabb3 box{{-0.2, 0, -0.2}, {0.2, 0.5, 0.2}};
  layout.objects = {{"a", {0.5, 0, 0.5, 0}, true, 0, "", box},
                    {"b", {2.5, 0, 1.5, 1.0}, true, 1, "", box},
                    {"c", {0, 0, 0, 0}, false, 2, "", box}};
  const std::vector<Clearance> clearances = {{geometry::Obb{{1.5, 0.5}, {0.5, 0.5}, 0}, true}};
  const std::vector<std::string> labels = {"Chair", "Table", "Lamp"};
  const std::string svg = RenderSvg(room, layout, clearances, labels);
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("class=\"room\""));
  EXPECT_THAT(svg, HasSubstr("class=\"door\""));
  EXPECT_THAT(svg, HasSubstr("class=\"door-clearance\""));
  EXPECT_THAT(svg, HasSubstr(">Chair<"));
  EXPECT_THAT(svg, HasSubstr(">Table<"));
  EXPECT_THAT(svg, HasSubstr(GroupColour(0)));
  EXPECT_THAT(svg, HasSubstr(GroupColour(1)));
  EXPECT_THAT(svg, HasSubstr("not placed: c (Lamp)"));
  EXPECT_THAT(svg, HasSubstr("r&lt;1&gt;"));
  EXPECT_NE(GroupColour(0), GroupColour(1));
  EXPECT_EQ(svg, RenderSvg(room, layout, clearances, labels));
}

}  // namespace
}  // namespace hl::render
