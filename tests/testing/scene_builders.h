// Tiny scenes built by hand for the tests: models, placed objects, rooms and their openings.
// Plain functions over the scene's value types; every length is in metres and every angle in
// radians, in the scene's frame (Y up, the floor at y = 0, a room's floor polygon in x-z).
#pragma once

#include <string>

#include "core/scene/scene.h"

namespace hl::testing {

// A model whose box is centred on the origin in x and z and stands on y = 0. `size` is the full
// extent of the box (width x, height y, depth z): the box spans [-size.x / 2, size.x / 2] x
// [0, size.y] x [-size.z / 2, size.z / 2]. [m]
scene::Model MakeModel(const std::string& id, const std::string& category, scene::Vec3 size,
                       scene::Tier tier = scene::Tier::kFloor, bool dominant = false);

// An object of `model` at (x, y, z), turned by `theta` about +Y, scaled by `scale`; by default
// at the origin, unturned and unscaled (the pose the layout engine is asked to find). [m, rad]
scene::Object MakeObject(const std::string& id, const std::string& model, double x = 0,
                         double z = 0, double theta = 0, double y = 0,
                         scene::Vec3 scale = {1, 1, 1});

// The axis-aligned rectangle [0, width] x [0, depth], counter-clockwise; no openings or objects.
scene::Room RectRoom(const std::string& id, double width, double depth);
// An L: the width x depth rectangle of RectRoom without its corner cut_w x cut_d at
// (width, depth), counter-clockwise.
scene::Room LRoom(const std::string& id, double width, double depth, double cut_w, double cut_d);

// A door whose box spans (x0, z0) to (x1, z1) on the floor plan, from the floor up to `height`.
scene::Opening Door(const std::string& id, double x0, double z0, double x1, double z1,
                    double height = 2.0);
// A window whose box spans (x0, z0) to (x1, z1) on the floor plan, from `bottom` up to `top`.
scene::Opening Window(const std::string& id, double x0, double z0, double x1, double z1,
                      double bottom, double top);

}  // namespace hl::testing
