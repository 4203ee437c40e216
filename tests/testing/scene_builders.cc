#include "tests/testing/scene_builders.h"

namespace hl::testing {

scene::Model MakeModel(const std::string& id, const std::string& category, scene::Vec3 size,
                       scene::Tier tier, bool dominant) {
  scene::Model m;
  m.id = id;
  m.category = category;
  m.bbox = {{-size.x / 2, 0, -size.z / 2}, {size.x / 2, size.y, size.z / 2}};
  m.tier = tier;
  m.dominant = dominant;
  return m;
}

scene::Object MakeObject(const std::string& id, const std::string& model, double x, double z,
                         double theta, double y, scene::Vec3 scale) {
  scene::Object o;
  o.id = id;
  o.model_id = model;
  o.scale = scale;
  o.transform = {x, y, z, theta};
  return o;
}

scene::Room RectRoom(const std::string& id, double width, double depth) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon({{0, 0}, {width, 0}, {width, depth}, {0, depth}});
  return room;
}

scene::Room LRoom(const std::string& id, double width, double depth, double cut_w, double cut_d) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon({{0, 0},
                                  {width, 0},
                                  {width, depth - cut_d},
                                  {width - cut_w, depth - cut_d},
                                  {width - cut_w, depth},
                                  {0, depth}});
  return room;
}

scene::Opening Door(const std::string& id, double x0, double z0, double x1, double z1,
                    double height) {
  return {id, scene::OpeningKind::kDoor, {{x0, 0, z0}, {x1, height, z1}}};
}

scene::Opening Window(const std::string& id, double x0, double z0, double x1, double z1,
                      double bottom, double top) {
  return {id, scene::OpeningKind::kWindow, {{x0, bottom, z0}, {x1, top, z1}}};
}

}  // namespace hl::testing
