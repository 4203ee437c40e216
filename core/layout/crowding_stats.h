// Stats by crowding degree (design 3.10 and 5): per bucket of width 0.1, rooms, rooms ok, objects
// discarded and latency percentiles. Shared by `hyperlayout layout` and the coordinator so both
// write the same stats.json.
#pragma once

#include <string>
#include <vector>

#include "absl/types/span.h"
#include "core/scene/scene.h"

namespace hl::layout {

// One laid-out (or failed) room, as the stats see it.
struct RoomRecord {
  std::string file;  // input file name ("" for rooms that came without one)
  std::string room_id;
  int layout_index = 0;
  bool ok = false;    // a layout was produced (objects may still be discarded)
  std::string error;  // why not, when !ok
  int objects = 0;    // objects in the room
  scene::LayoutStats stats;
};

inline constexpr double kCrowdingBucketWidth = 0.1;

struct CrowdingBucket {
  double crowding_lo = 0;  // [lo, lo + width)
  double crowding_hi = 0;
  int rooms = 0;
  int rooms_ok = 0;  // laid out with every object placed
  int objects_discarded = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;  // engine time per room (stats.total_us)
};

// Buckets of `width` over the rooms that produced a layout (failed rooms have no crowding degree),
// ascending, empty buckets left out. Percentiles are nearest-rank.
std::vector<CrowdingBucket> BucketByCrowding(absl::Span<const RoomRecord> records,
                                             double width = kCrowdingBucketWidth);

// What the buckets are made of, for callers that keep them as rooms arrive (the coordinator):
// the bucket of a crowding degree, a room's engine time in ms, and a bucket from its counts and
// times (`ms` in any order).
int CrowdingBucketIndex(double crowding, double width = kCrowdingBucketWidth);
inline double RoomMs(const scene::LayoutStats& stats) {
  return static_cast<double>(stats.total_us) / 1000.0;
}
CrowdingBucket MakeCrowdingBucket(int index, double width, int rooms, int rooms_ok,
                                  int objects_discarded, std::vector<double> ms);

// Nearest-rank percentile (q in [0, 1]) of `values` (copied and sorted). 0 for none.
double Percentile(std::vector<double> values, double q);

// Totals over records: rooms laid out, objects, objects discarded in the rooms laid out.
struct RecordTotals {
  int rooms_ok = 0;
  int objects = 0;
  int objects_discarded = 0;
};
RecordTotals Totals(absl::Span<const RoomRecord> records);

// The buckets as a fixed-width text table with a header line, for terminals.
std::string CrowdingTable(absl::Span<const CrowdingBucket> buckets);

// stats.json: totals, the buckets and one entry per room (records in the given order). With
// `with_timing` false every time field is written as 0, so two runs compare byte for byte.
std::string StatsJson(absl::Span<const RoomRecord> records, bool with_timing = true);
// One JSON object per line for each record that failed: {"file", "room", "layout_index",
// "message"} (errors.jsonl beside stats.json). Empty when none failed.
std::string ErrorsJsonl(absl::Span<const RoomRecord> records);

}  // namespace hl::layout
