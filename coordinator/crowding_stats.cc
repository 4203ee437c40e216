#include "coordinator/crowding_stats.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hl::coordinator {
namespace {

double NearestRank(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  rank = std::clamp<size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

}  // namespace

void CrowdingStats::Add(double crowding, bool ok, int objects_discarded, double latency_ms) {
  int index = std::isfinite(crowding) ? static_cast<int>(std::floor(crowding / kBucketWidth + 1e-9)) : 0;
  index = std::max(index, 0);
  Bucket& b = buckets_[index];
  ++b.rooms;
  ++rooms_;
  if (ok) {
    ++b.rooms_ok;
    b.latencies_ms.push_back(latency_ms);
  }
  b.objects_discarded += objects_discarded;
}

v1::StatsSnapshot CrowdingStats::Snapshot() const {
  v1::StatsSnapshot snapshot;
  for (const auto& [index, b] : buckets_) {
    auto* out = snapshot.add_buckets();
    out->set_lo(index * kBucketWidth);
    out->set_hi((index + 1) * kBucketWidth);
    out->set_rooms(b.rooms);
    out->set_rooms_ok(b.rooms_ok);
    out->set_objects_discarded(b.objects_discarded);
    std::vector<double> sorted = b.latencies_ms;
    std::sort(sorted.begin(), sorted.end());
    out->set_p50_ms(NearestRank(sorted, 0.50));
    out->set_p90_ms(NearestRank(sorted, 0.90));
    out->set_p99_ms(NearestRank(sorted, 0.99));
    out->set_max_ms(sorted.empty() ? 0 : sorted.back());
  }
  return snapshot;
}

std::string StatsJson(const v1::StatsSnapshot& stats) {
  std::string out = "{\n  \"bucket_width\": 0.1,\n  \"buckets\": [";
  for (int i = 0; i < stats.buckets_size(); ++i) {
    const auto& b = stats.buckets(i);
    absl::StrAppend(&out, i ? ",\n" : "\n",
                    absl::StrFormat("    {\"crowding_lo\": %.1f, \"crowding_hi\": %.1f, \"rooms\": %d, "
                                    "\"rooms_ok\": %d, \"objects_discarded\": %d, \"p50_ms\": %.3f, "
                                    "\"p90_ms\": %.3f, \"p99_ms\": %.3f, \"max_ms\": %.3f}",
                                    b.lo(), b.hi(), b.rooms(), b.rooms_ok(), b.objects_discarded(),
                                    b.p50_ms(), b.p90_ms(), b.p99_ms(), b.max_ms()));
  }
  absl::StrAppend(&out, stats.buckets_size() ? "\n  ]\n}\n" : "]\n}\n");
  return out;
}

}  // namespace hl::coordinator
