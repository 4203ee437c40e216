// Top-down SVG preview of one room's layout (design 6): the room polygon, openings and their
// clearance blocks, each coherent group in its own colour, object labels.
#pragma once

#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/geometry/geometry.h"
#include "core/scene/scene.h"

namespace hl::render {

// An opening's clearance block, drawn hatched (core/layout/openings.h computes them).
struct Clearance {
  geometry::Obb box;
  bool door = true;
};

struct SvgOptions {
  double pixels_per_metre = 100;  // [px/m]
  double margin_m = 0.4;          // around the room's bounds [m]
};

// `layout.objects[i]` belongs to `room.objects[i]`; `labels[i]` (when given) names object i, else
// its model id. Unplaced objects are not drawn but listed under the plan. Pure and deterministic.
std::string RenderSvg(const scene::Room& room, const scene::RoomLayout& layout,
                      absl::Span<const Clearance> clearances,
                      absl::Span<const std::string> labels = {}, const SvgOptions& options = {});

// A distinct colour for group `group` ("#rrggbb"), stable across runs.
std::string GroupColour(int group);

// `s` with &, <, > and " replaced by entities, for SVG and HTML text and attributes.
std::string EscapeXml(absl::string_view s);

}  // namespace hl::render
