// Stats by crowding degree (design 5): buckets of width 0.1 of rooms, rooms laid out, objects
// discarded and latency percentiles.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Confined to its owner (the scheduler's executor).
class CrowdingStats {
 public:
  static constexpr double kBucketWidth = 0.1;

  // One finished room unit. `ok`: it has a layout; `latency_ms`: the engine's wall time for it.
  void Add(double crowding, bool ok, int objects_discarded, double latency_ms);
  // Buckets in ascending order of crowding, percentiles by nearest rank.
  v1::StatsSnapshot Snapshot() const;
  int64_t rooms() const { return rooms_; }

 private:
  struct Bucket {
    int64_t rooms = 0;
    int64_t rooms_ok = 0;
    int64_t objects_discarded = 0;
    std::vector<double> latencies_ms;
  };
  std::map<int, Bucket> buckets_;
  int64_t rooms_ = 0;
};

// The stats.json document for a snapshot (pretty-printed, stable key order).
std::string StatsJson(const v1::StatsSnapshot& stats);

}  // namespace hl::coordinator
