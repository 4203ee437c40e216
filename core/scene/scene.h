// The scene model (design 2): models, objects, openings, rooms, and the layout a room receives.
// Plain value types; immutable once built and safe to share between threads.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/geometry/geometry.h"

namespace hl::scene {

using geometry::Obb;
using geometry::Polygon;
using geometry::Vec2;
using geometry::Vec3;

struct Aabb3 {
  Vec3 min;
  Vec3 max;
  Vec3 Size() const { return {max.x - min.x, max.y - min.y, max.z - min.z}; }
  Vec3 Center() const { return {(min.x + max.x) / 2, (min.y + max.y) / 2, (min.z + max.z) / 2}; }
  friend bool operator==(const Aabb3&, const Aabb3&) = default;
};

// Position [m] and rotation about +Y [rad], the design's convention (geometry::Rotate).
struct Transform {
  double x = 0, y = 0, z = 0;
  double theta = 0;
  friend bool operator==(const Transform&, const Transform&) = default;
};
// Composes: `child` given in `parent`'s frame -> world. Positions are not scaled here.
Transform Compose(const Transform& parent, const Transform& child);
// Inverse of Compose: `world` expressed in `frame`.
Transform Relative(const Transform& frame, const Transform& world);

// Which layer an object lives on: collisions are only checked within a tier (design 3.4).
enum class Tier : int { kRug = 0, kFloor = 1, kSurface = 2, kWall = 3, kCeiling = 4 };
absl::string_view TierName(Tier tier);
std::optional<Tier> ParseTier(absl::string_view name);

// One specific furniture model (an "instance" in the paper's sense).
struct Model {
  std::string id;
  std::string category;
  Aabb3 bbox;  // model space, scale 1 [m]
  Tier tier = Tier::kFloor;
  bool dominant = false;  // may lead a coherent group
};

// "Double Bed", "double-bed" -> "double_bed": lower case, runs of other characters as one '_'.
std::string NormalizeCategory(absl::string_view category);
// The last resort for a model's tier (design 2), when neither the catalog nor the data gives one:
// an explicit table of whole normalized category names (never substrings: `tv_stand` is floor
// furniture, `Lighting` hangs from the ceiling); a category not in the table is floor furniture.
Tier DefaultTierForCategory(absl::string_view category);
// Pieces that stand in runs along a wall and turn its corners (kitchen counters, wardrobes,
// shelving): the run's name ("kitchen_cabinet", "wardrobe", "shelving", "hanging_cabinet"), or ""
// for a category that stands alone. An explicit table of whole normalized category names.
absl::string_view RunFamilyForCategory(absl::string_view category);
// Dominant-capable by default (case-insensitive, matched on words: "Double_Bed", "coffee table").
bool DefaultDominantForCategory(absl::string_view category);

// Models by id. Confined to its owner while being filled; immutable (thread-safe reads) after.
class ModelCatalog {
 public:
  // Adds or replaces a model.
  void Add(Model model);
  // nullptr when unknown.
  const Model* Find(absl::string_view id) const;
  size_t size() const { return models_.size(); }
  // Model ids in ascending order (deterministic iteration).
  std::vector<std::string> SortedIds() const;

 private:
  absl::flat_hash_map<std::string, Model> models_;
};

// A model placed in a room.
struct Object {
  std::string id;  // unique in the room
  std::string model_id;
  Vec3 scale{1, 1, 1};
  Transform transform;
  // Model-space AABB when the input carries one (SK `bbox` is world-space; readers convert);
  // used when the catalog does not know the model.
  std::optional<Aabb3> local_bbox;
  // The input's own category (SK `coarseSemantic`), when it gives one. Only the evaluator reads
  // it, for a model the catalog does not know; the layout engine goes by the catalog.
  std::string category;
};

enum class OpeningKind { kDoor, kWindow };
struct Opening {
  std::string id;
  OpeningKind kind = OpeningKind::kDoor;
  Aabb3 box;  // world space [m]
};

struct Room {
  std::string id;
  std::string type;     // "Bedroom", "LivingRoom", ... ("" when unknown)
  Polygon shape;        // counter-clockwise floor polygon [m]
  double height = 2.8;  // [m]
  std::vector<Opening> openings;
  std::vector<Object> objects;
};

// Checks the design-2 invariants: valid polygon, finite numbers, positive sizes, unique object ids.
// Errors are InvalidArgument naming the room and the field ("room 'r1': objects[3].scale: ...").
absl::Status ValidateRoom(const Room& room);
// Upper bounds ValidateRoom enforces before any check that is not linear, so that no room costs
// more than a fraction of a second to validate (servers apply lower limits of their own).
inline constexpr size_t kMaxRoomVertices = 10000;
inline constexpr size_t kMaxRoomObjects = 5000;
inline constexpr size_t kMaxRoomOpenings = 1000;
// The floor's extent along either axis, at most: the engine's work grows with wall length (poses
// per metre of wall), and no room is a kilometre across. [m]
inline constexpr double kMaxRoomExtentM = 1000;
// An object's id and model id, at most: the engine builds keys of model-id pairs for each pair
// of objects (the prior lookups), so their cost grows with the square of the objects times this.
// 3D-FRONT's ids are UUIDs of 36 characters. [bytes]
inline constexpr size_t kMaxIdBytes = 256;

// World footprint of `object` using model-space box `bbox`: centre of the scaled box rotated and
// translated, half extents scaled.
Obb Footprint(const Aabb3& bbox, const Vec3& scale, const Transform& transform);
// Top of the object above the floor [m].
double TopHeight(const Aabb3& bbox, const Vec3& scale, const Transform& transform);
// The transform that puts the footprint centre of an object of model box `bbox` at `centre`,
// turned by `theta`, with its bottom at `bottom` [m]: Footprint and the box's bottom inverted.
Transform PoseForFootprint(const Aabb3& bbox, const Vec3& scale, Vec2 centre, double bottom,
                           double theta);

// What the layout engine decided for one object.
struct ObjectLayout {
  std::string object_id;
  Transform transform;
  bool placed = false;
  int group_id = -1;
  std::string parent_id;  // its dominant; empty for a group root or a lone object
  Aabb3 local_bbox;       // the model-space AABB used
};

// Timing and counts of one room's layout (design 3.10).
struct LayoutStats {
  double crowding = 0;  // sum of group footprint areas / floor area
  int64_t grouping_us = 0;
  int64_t prior_fetch_us = 0;
  int64_t sampling_us = 0;
  int64_t arranging_us = 0;
  int64_t total_us = 0;
  int64_t poses_tried = 0;
  int groups = 0;
  int groups_discarded = 0;
  int objects_discarded = 0;
  int groups_degraded = 0;  // groups that shed secondaries to fit (design 3.8)
  int objects_alone = 0;    // shed objects placed as groups of their own
  int hyper_used = 0;
  int hyper_missing = 0;
  int hyper_fallback = 0;  // groups sampled pairwise because a hyper-relation was missing
};

struct RoomLayout {
  std::string room_id;
  int layout_index = 0;
  uint64_t seed = 0;
  std::vector<ObjectLayout> objects;  // same order as Room::objects
  LayoutStats stats;
};

}  // namespace hl::scene
