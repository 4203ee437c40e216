// Private to hl::corpus: a room under construction and the placement of coherent groups against
// its walls with the corpus's plausibility rules (see corpus.h). Confined to one thread.
#pragma once

#include <string>
#include <vector>

#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "core/scene/scene.h"

namespace hl::corpus::internal {

// One member of a group plan.
struct Member {
  const scene::Model* model = nullptr;
  // Floor, rug and wall members: pose in the group frame (the dominant at the origin facing +z).
  // Surface members: pose in the support's frame (y is ignored: they stand on its top).
  // Wall members: z is ignored; they hang with their back on the group's wall.
  scene::Transform pose;
  int support = -1;  // index of the member a surface object stands on
};

struct GroupPlan {
  std::vector<Member> members;  // members[0] is the group's root
  double lift_min = 0;          // distance of the group's back from its wall [m]
  double lift_max = 0.02;
};

struct Wall {
  geometry::Vec2 a, b, dir, normal;  // normal points into the room
  double length = 0;
  double theta = 0;  // rotation that maps local +x to dir and local +z to normal
};

class RoomBuilder {
 public:
  // `shape` must be counter-clockwise and valid.
  RoomBuilder(std::string room_id, std::string type, geometry::Polygon shape, double height);

  const std::vector<Wall>& walls() const { return walls_; }

  // Adds a door or window of width `width` at distance `offset` along wall `wall` when it keeps
  // 0.3 m from the other openings on that wall; its box lies outside the wall line (0.12 m deep).
  bool AddOpening(scene::OpeningKind kind, int wall, double offset, double width, double bottom,
                  double top);

  // Places the group against a wall (up to `attempts` tries). Secondaries get pose noise and, with
  // a small probability, an outlier pose; the root does not. Returns false when no pose passed.
  bool PlaceGroup(const GroupPlan& plan, base::Rng& rng, int attempts);

  scene::Room Finish() &&;

 private:
  struct Placed {
    geometry::Obb box;
    scene::Tier tier;
    double bottom = 0, top = 0;
    int group = -1;
    bool seat = false, table = false;
  };

  bool Acceptable(const Placed& p, const std::vector<Placed>& group_members) const;
  bool Compatible(const Placed& p, const Placed& q, bool same_group) const;

  scene::Room room_;
  std::vector<Wall> walls_;
  std::vector<geometry::Obb> door_zones_;
  std::vector<geometry::Obb> window_zones_;
  std::vector<double> window_mid_;
  std::vector<geometry::Obb> opening_boxes_;
  std::vector<int> opening_wall_;
  std::vector<Placed> placed_;
  int groups_ = 0;
  int doors_ = 0, windows_ = 0;
};

}  // namespace hl::corpus::internal
