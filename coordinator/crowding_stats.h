// Stats by crowding degree of a job (design 5), streamed to clients as StatsSnapshot events: the
// same buckets `hyperlayout layout` writes (core/layout/crowding_stats.h).
#pragma once

#include <map>
#include <vector>

#include "core/layout/crowding_stats.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Confined to its owner (the scheduler's executor). Keeps per bucket its counts and one time per
// room (8 bytes), not the rooms' records: a job of a million rooms holds 8 MB here.
class CrowdingStats {
 public:
  // A room's result: its crowding degree, objects discarded and time count when it was laid out.
  void Add(const layout::RoomRecord& record);
  // The same buckets as layout::BucketByCrowding over every record added.
  v1::StatsSnapshot Snapshot() const;

 private:
  struct Bucket {
    int rooms = 0;
    int rooms_ok = 0;
    int objects_discarded = 0;
    std::vector<double> ms;
  };
  std::map<int, Bucket> buckets_;
};

v1::StatsSnapshot StatsToProto(const std::vector<layout::CrowdingBucket>& buckets);
std::vector<layout::CrowdingBucket> StatsFromProto(const v1::StatsSnapshot& stats);

}  // namespace hl::coordinator
