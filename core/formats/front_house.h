// 3D-FRONT house JSON import (design 2 and its appendix): rooms with the floor polygon from the
// room's Floor mesh triangles, doors and windows, furniture with sizes and categories.
//
// Conventions:
// - Only furniture entries with `valid: true` are used (an absent `valid` counts as true).
// - A child's world point is R(rot) (v * scale) + pos with rot a quaternion [x, y, z, w]; an
//   object's theta is the yaw of its rotated local x axis (geometry::YawFromQuaternion).
// - Model sizes (full extents at scale 1, metres) come from the furniture entry's `bbox` or `size`
//   ([x, y, z], or {"min", "max"}), else from model_info's toolbox `boundingBox` (centimetres).
//   The model-space AABB is centred in x and z and stands on y = 0.
// - Categories come from model_info (`category`, else `super-category`, else `category_id`), else
//   the furniture entry's `category`, else "unknown"; tier and dominance follow the category.
// - Openings: meshes of type Door, Hole, Pocket (doors) and Window, BayWindow (windows), as the
//   world AABB of their vertices (empty meshes are skipped), and furniture whose category contains
//   "door" or "window".
// - Floor: meshes of type Floor (or ""); the polygon is the outer boundary of the union of their
//   triangles (geometry::UnionOutline with weld_m).
// - Room height: the highest vertex of the room's other meshes (walls, ceiling) when above 1 m,
//   else 2.8 m.
// - Filters: a child scale outside [min_child_scale, max_child_scale] makes the room an error;
//   rooms with fewer than `min_furniture` furniture items are skipped with a reason.
// Pure functions, thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/base/env.h"
#include "core/geometry/geometry.h"
#include "core/scene/scene.h"

namespace hl::formats {

// One 3D-FUTURE model's entry of model_info.json.
struct FrontModelEntry {
  std::string category;
  std::optional<scene::Vec3> size;  // full extents [m] (toolbox form only)
};

struct FrontModelInfo {
  absl::flat_hash_map<std::string, FrontModelEntry> models;  // by model id (jid)
};

// Reads both forms: a list of {model_id, super-category, category, ...} and the toolbox dict
// {jid: {category_id, boundingBox: {xLen, yLen, zLen}}} (centimetres). Entries without an id are
// skipped. InvalidArgument naming `name` when the text is not JSON or neither form.
[[nodiscard]] absl::StatusOr<FrontModelInfo> ParseFrontModelInfo(absl::string_view json_text,
                                                                 absl::string_view name);
[[nodiscard]] absl::StatusOr<FrontModelInfo> ReadFrontModelInfo(
    const std::string& path, base::Env* env = base::Env::Default());

struct FrontOptions {
  double min_child_scale = 1e-5;  // smaller child scales reject the room
  double max_child_scale = 5;     // larger child scales reject the room
  int min_furniture = 2;          // rooms with fewer furniture items are skipped
  double weld_m = 1e-4;           // floor vertices closer than this are one vertex [m]
};

struct FrontSkippedRoom {
  std::string room_id;
  std::string reason;
};

struct FrontHouse {
  std::string house_id;  // the house's uid (file stem when absent)
  // Rooms that passed the filters, in scene.room order: the room or why it was rejected.
  std::vector<absl::StatusOr<scene::Room>> rooms;
  std::vector<FrontSkippedRoom> skipped;
  scene::ModelCatalog catalog;               // the furniture models the rooms use
  std::vector<absl::Status> catalog_errors;  // furniture without a usable size, ...
};

// Parses a house. InvalidArgument naming `name` for text that is not JSON, not an object or
// without scene.room; per-room problems are per-room errors.
[[nodiscard]] absl::StatusOr<FrontHouse> ParseFrontHouse(absl::string_view json_text,
                                                         absl::string_view name,
                                                         const FrontModelInfo* model_info = nullptr,
                                                         const FrontOptions& options = {});
[[nodiscard]] absl::StatusOr<FrontHouse> ReadFrontHouse(const std::string& path,
                                                        const FrontModelInfo* model_info = nullptr,
                                                        const FrontOptions& options = {},
                                                        base::Env* env = base::Env::Default());

}  // namespace hl::formats
