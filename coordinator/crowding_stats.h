// Stats by crowding degree of a job (design 5), streamed to clients as StatsSnapshot events: the
// same buckets `hyperlayout layout` writes (core/layout/crowding_stats.h).
#pragma once

#include <vector>

#include "core/layout/crowding_stats.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Confined to its owner (the scheduler's executor).
class CrowdingStats {
 public:
  void Add(layout::RoomRecord record) { records_.push_back(std::move(record)); }
  v1::StatsSnapshot Snapshot() const;
  const std::vector<layout::RoomRecord>& records() const { return records_; }

 private:
  std::vector<layout::RoomRecord> records_;
};

v1::StatsSnapshot StatsToProto(const std::vector<layout::CrowdingBucket>& buckets);
std::vector<layout::CrowdingBucket> StatsFromProto(const v1::StatsSnapshot& stats);

}  // namespace hl::coordinator
