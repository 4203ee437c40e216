#include "coordinator/crowding_stats.h"

namespace hl::coordinator {

void CrowdingStats::Add(const layout::RoomRecord& record) {
  if (!record.ok) return;  // a failed room has no crowding degree
  Bucket& b = buckets_[layout::CrowdingBucketIndex(record.stats.crowding)];
  ++b.rooms;
  b.rooms_ok += record.stats.objects_discarded == 0 ? 1 : 0;
  b.objects_discarded += record.stats.objects_discarded;
  b.ms.push_back(layout::RoomMs(record.stats));
}

v1::StatsSnapshot CrowdingStats::Snapshot() const {
  std::vector<layout::CrowdingBucket> buckets;
  for (const auto& [index, b] : buckets_) {
    buckets.push_back(layout::MakeCrowdingBucket(index, layout::kCrowdingBucketWidth, b.rooms,
                                                 b.rooms_ok, b.objects_discarded, b.ms));
  }
  return StatsToProto(buckets);
}

v1::StatsSnapshot StatsToProto(const std::vector<layout::CrowdingBucket>& buckets) {
  v1::StatsSnapshot out;
  for (const auto& b : buckets) {
    auto* p = out.add_buckets();
    p->set_lo(b.crowding_lo);
    p->set_hi(b.crowding_hi);
    p->set_rooms(b.rooms);
    p->set_rooms_ok(b.rooms_ok);
    p->set_objects_discarded(b.objects_discarded);
    p->set_p50_ms(b.p50_ms);
    p->set_p90_ms(b.p90_ms);
    p->set_p99_ms(b.p99_ms);
    p->set_max_ms(b.max_ms);
  }
  return out;
}

std::vector<layout::CrowdingBucket> StatsFromProto(const v1::StatsSnapshot& stats) {
  std::vector<layout::CrowdingBucket> out;
  for (const auto& p : stats.buckets()) {
    layout::CrowdingBucket b;
    b.crowding_lo = p.lo();
    b.crowding_hi = p.hi();
    b.rooms = static_cast<int>(p.rooms());
    b.rooms_ok = static_cast<int>(p.rooms_ok());
    b.objects_discarded = static_cast<int>(p.objects_discarded());
    b.p50_ms = p.p50_ms();
    b.p90_ms = p.p90_ms();
    b.p99_ms = p.p99_ms();
    b.max_ms = p.max_ms();
    out.push_back(b);
  }
  return out;
}

}  // namespace hl::coordinator
