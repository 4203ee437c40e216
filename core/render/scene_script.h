// The 3D view's data for one room layout (the report page's scenes/<stem>.js, read by
// report/report.js): one call hlScene({...}) with the floor polygon, the wall height, the openings
// and the furniture as boxes, after the layout and, for an input that had a layout of its own,
// before it. Units are metres, y is up, the floor is at y = 0; theta is the yaw about +y, the same
// angle as Three.js's rotation.y (geometry::Rotate).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/scene/scene.h"

namespace hl::render {

struct SceneScriptInput {
  std::string stem;  // the preview's file stem: names the scene in the page
  std::string file;  // the input file the room came from
  const scene::Room* room = nullptr;
  const scene::RoomLayout* layout = nullptr;  // layout->objects[i] belongs to room->objects[i]
  std::vector<std::string> labels;            // labels[i] names object i (category), else model id
  // Model-space box of input object i (catalog model, else the input's own box); nullopt when
  // unknown: the object is then left out of "before".
  std::vector<std::optional<scene::Aabb3>> input_boxes;
};

// "hlScene({...});\n". "before" is present when the input's objects stand at two or more
// different places (a furnished room, not a list of models at the origin). Pure and deterministic.
std::string SceneScript(const SceneScriptInput& input);

}  // namespace hl::render
