// SK-format scenes (the reference system's scene JSON, design 2): reading into scene::Room and
// writing layouts back with every input field kept.
//
// Reading conventions (those of the reference system's scene files):
// - A file is one document {"rooms": [room, ...], "coarseWallHeight": h, ...}.
// - room.roomShape = [[x, z], ...] is the floor polygon; it is made counter-clockwise and checked
//   with geometry::Polygon::Validate.
// - room.id names the room (missing: "<file stem>_<index>", written back under "id");
//   room.roomTypes[0] is Room::type.
// - Room::height: room.bbox max.y - min.y when positive (empty rooms carry an inverted sentinel
//   box), else the room's or the document's coarseWallHeight, else 2.8 m.
// - objList entries with coarseSemantic (or format) "Door"/"Window" are openings (their world
//   `bbox`); so are such entries of blockList (deduplicated by id, then by box). Other blockList
//   entries are kept in the JSON but not modelled. Every other objList entry is furniture.
// - Furniture: modelId (required), translate (required), rotate (Euler XYZ as in Three.js; the yaw
//   of the rotated local x axis is theta, so [pi, a, pi] gives pi - a; without rotate, `orient`),
//   scale (default 1); a rotate of [0, a, 0] gives theta = a bit for bit. A missing id becomes
//   "<roomId>/<objList index>" (written out under "id"). The object's `bbox` is world space:
//   local_bbox is derived by moving its centre into the model frame (undo translate, rotation,
//   scale) and solving the rotated-box extents
//   e_x = |cos t| h_x + |sin t| h_z, e_z = |sin t| h_x + |cos t| h_z; within 0.1 of 45 degrees
//   (|cos 2t| < 0.1) the system is ill-conditioned and the box is taken square in plan.
// - Openings without an id get "<roomId>/objList[i]" (or blockList[i]).
// - Errors are InvalidArgument "file 'x.json': room 'r': objList[3].translate: ...". One bad room
//   is a per-room error; the others still parse.
//
// Writing: WriteSkRoom updates translate, rotate, orient and adds per object placed, groupId,
// parentId (null when none) and localBbox, plus room-level layoutStats. An object whose layout
// transform equals the one read keeps its translate/rotate/orient untouched. Output is compact
// JSON and deterministic (same input, same bytes).
//
// All functions are pure and thread-safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/base/env.h"
#include "core/scene/scene.h"

namespace hl::formats {

struct SkRoom {
  scene::Room room;
  // The room's JSON object, compact: what WriteSkRoom takes (empty without
  // SkReadOptions::source_json).
  std::string source_json;
};

// A document as ParseSkScene read it (ids filled in), kept for WriteSkScene. Immutable: scenes
// copied from one another share it.
struct SkParsedDocument;

// What ParseSkScene keeps besides the rooms. A batch that only writes the scene back wants the
// document and no source text: it is then parsed once and serialised once.
struct SkReadOptions {
  bool source_json = true;     // fill SkScene::source_json and SkRoom::source_json
  bool keep_document = false;  // fill SkScene::document
};

struct SkScene {
  std::string file_name;
  // The whole document, compact (empty without SkReadOptions::source_json).
  std::string source_json;
  // rooms[i] is the document's rooms[i]: the parsed room or why it was rejected.
  std::vector<absl::StatusOr<SkRoom>> rooms;
  // With SkReadOptions::keep_document: what WriteSkScene writes from instead of source_json.
  std::shared_ptr<const SkParsedDocument> document;
};

// Parses a whole SK document. InvalidArgument naming the file for text that is not JSON (e.g.
// truncated), a document that is not an object or has no rooms array.
[[nodiscard]] absl::StatusOr<SkScene> ParseSkScene(absl::string_view json_text,
                                                   absl::string_view file_name,
                                                   const SkReadOptions& options = {});
// Reads `path`; the file name is its basename.
[[nodiscard]] absl::StatusOr<SkScene> ReadSkFile(const std::string& path,
                                                 base::Env* env = base::Env::Default(),
                                                 const SkReadOptions& options = {});

// Parses one room object (as in SkRoom::source_json; its "id" is required here). `context`
// prefixes errors, e.g. "file 'x.json'" or "request 7"; it may be empty. The height defaults to
// the room's own coarseWallHeight, else 2.8 m.
[[nodiscard]] absl::StatusOr<scene::Room> ParseSkRoom(absl::string_view room_json,
                                                      absl::string_view context);

// The room JSON with `layout` applied (see the header comment). InvalidArgument when the text is
// not a room object, when layout.room_id (if set) differs from the room's id or when the layout
// names an object the room does not have. Furniture the layout does not mention keeps its pose
// and is marked placed = false.
[[nodiscard]] absl::StatusOr<std::string> WriteSkRoom(absl::string_view room_json,
                                                      const scene::RoomLayout& layout);

// The whole document with each room that has a layout (matched by room id) rewritten as
// WriteSkRoom does; rooms without one (or that failed to parse) are written unchanged. Written
// from scene.document when it is set, else from scene.source_json: the same bytes either way.
// InvalidArgument for a layout whose room is not in the scene or two layouts for one room.
[[nodiscard]] absl::StatusOr<std::string> WriteSkScene(const SkScene& scene,
                                                       absl::Span<const scene::RoomLayout> layouts);

// An SK-format document for `rooms` (the form of the reference system's empty room frames plus
// furniture): per room id, roomTypes, bbox (floor bounds, y from 0 to the height), roomShape,
// roomNorm/roomOrient (inward normal and its angle per edge), objList (openings as Door/Window
// entries, then the furniture with world bbox from the catalog model or local_bbox, coarseSemantic
// = the model's category, rotate [0, theta, 0]) and blockList (the openings). ParseSkScene reads
// it back with the same ids, poses, openings and shape. Deterministic.
std::string WriteSkDocument(absl::Span<const scene::Room> rooms, const scene::ModelCatalog& catalog,
                            absl::string_view origin);

// Yaw (rotation about +Y, design convention) of the Three.js Euler XYZ rotation `rotate`.
double YawFromEulerXyz(const scene::Vec3& rotate);
// Model-space AABB of an object whose world-space AABB is `world` (see the header comment).
scene::Aabb3 LocalBboxFromWorld(const scene::Aabb3& world, const scene::Vec3& scale,
                                const scene::Transform& transform);
// World-space AABB of model-space `local` placed with `scale` and `transform`.
scene::Aabb3 WorldBbox(const scene::Aabb3& local, const scene::Vec3& scale,
                       const scene::Transform& transform);

}  // namespace hl::formats
