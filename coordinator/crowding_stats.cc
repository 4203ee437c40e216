#include "coordinator/crowding_stats.h"

namespace hl::coordinator {

v1::StatsSnapshot CrowdingStats::Snapshot() const {
  return StatsToProto(layout::BucketByCrowding(records_));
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
