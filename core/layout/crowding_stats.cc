#include "core/layout/crowding_stats.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hl::layout {
namespace {

std::string Quote(absl::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          absl::StrAppendFormat(&out, "\\u%04x", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string Num(double v) { return std::isfinite(v) ? absl::StrFormat("%.6g", v) : "null"; }

// The nearest rank of quantile `q` among `n` values, as a 0-based position of the sorted values.
size_t NearestRank(size_t n, double q) {
  const double rank = std::ceil(q * static_cast<double>(n));
  return static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(n))) - 1;
}

double PercentileOfSorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[NearestRank(sorted.size(), q)];
}

}  // namespace

double Percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return PercentileOfSorted(values, q);
}

int CrowdingBucketIndex(double crowding, double width) {
  return static_cast<int>(std::floor(crowding / width));
}

CrowdingBucket MakeCrowdingBucket(int index, double width, int rooms, int rooms_ok,
                                  int objects_discarded, std::vector<double> ms) {
  CrowdingBucket b;
  b.crowding_lo = index * width;
  b.crowding_hi = (index + 1) * width;
  b.rooms = rooms;
  b.rooms_ok = rooms_ok;
  b.objects_discarded = objects_discarded;
  if (ms.empty()) return b;
  // The values at the four ranks, as sorting would place them, in linear time (a running job's
  // stats are made every second from every room's time): each selection partitions the values
  // after the previous rank.
  double* out[] = {&b.p50_ms, &b.p90_ms, &b.p99_ms, &b.max_ms};
  const double quantiles[] = {0.5, 0.9, 0.99, 1.0};
  auto from = ms.begin();
  for (size_t i = 0; i < 4; ++i) {
    const auto at = ms.begin() + static_cast<std::ptrdiff_t>(NearestRank(ms.size(), quantiles[i]));
    std::nth_element(from, at, ms.end());
    *out[i] = *at;
    from = at;
  }
  return b;
}

std::vector<CrowdingBucket> BucketByCrowding(absl::Span<const RoomRecord> records, double width) {
  std::map<int, std::vector<const RoomRecord*>> by_bucket;
  for (const RoomRecord& r : records) {
    if (!r.ok) continue;
    by_bucket[CrowdingBucketIndex(r.stats.crowding, width)].push_back(&r);
  }
  std::vector<CrowdingBucket> out;
  for (const auto& [index, list] : by_bucket) {
    int rooms_ok = 0, discarded = 0;
    std::vector<double> ms;
    for (const RoomRecord* r : list) {
      rooms_ok += r->stats.objects_discarded == 0 ? 1 : 0;
      discarded += r->stats.objects_discarded;
      ms.push_back(RoomMs(r->stats));
    }
    out.push_back(MakeCrowdingBucket(index, width, static_cast<int>(list.size()), rooms_ok,
                                     discarded, std::move(ms)));
  }
  return out;
}

std::string ErrorsJsonl(absl::Span<const RoomRecord> records) {
  std::string s;
  for (const RoomRecord& r : records) {
    if (r.ok) continue;
    absl::StrAppend(&s, "{\"file\":", Quote(r.file), ",\"room\":", Quote(r.room_id),
                    ",\"layout_index\":", r.layout_index, ",\"message\":", Quote(r.error), "}\n");
  }
  return s;
}

std::string StatsJson(absl::Span<const RoomRecord> records, bool with_timing) {
  auto t = [&](double v) { return with_timing ? v : 0.0; };
  int ok = 0, complete = 0, discarded = 0, objects = 0;
  std::vector<double> ms;
  for (const RoomRecord& r : records) {
    objects += r.objects;
    if (!r.ok) continue;
    ++ok;
    complete += r.stats.objects_discarded == 0 ? 1 : 0;
    discarded += r.stats.objects_discarded;
    ms.push_back(static_cast<double>(r.stats.total_us) / 1000.0);
  }
  std::string s = "{";
  absl::StrAppend(
      &s, "\"rooms\":", records.size(), ",\"rooms_laid_out\":", ok, ",\"rooms_ok\":", complete,
      ",\"rooms_failed\":", static_cast<int>(records.size()) - ok, ",\"objects\":", objects,
      ",\"objects_discarded\":", discarded, ",\"p50_ms\":", Num(t(Percentile(ms, 0.5))),
      ",\"p90_ms\":", Num(t(Percentile(ms, 0.9))), ",\"p99_ms\":", Num(t(Percentile(ms, 0.99))),
      ",\"max_ms\":", Num(t(Percentile(ms, 1.0))), ",\"buckets\":[");
  bool first = true;
  for (const CrowdingBucket& b : BucketByCrowding(records)) {
    absl::StrAppend(&s, first ? "" : ",", "{\"crowding_lo\":", Num(b.crowding_lo),
                    ",\"crowding_hi\":", Num(b.crowding_hi), ",\"rooms\":", b.rooms,
                    ",\"rooms_ok\":", b.rooms_ok, ",\"objects_discarded\":", b.objects_discarded,
                    ",\"p50_ms\":", Num(t(b.p50_ms)), ",\"p90_ms\":", Num(t(b.p90_ms)),
                    ",\"p99_ms\":", Num(t(b.p99_ms)), ",\"max_ms\":", Num(t(b.max_ms)), "}");
    first = false;
  }
  absl::StrAppend(&s, "],\"per_room\":[");
  first = true;
  for (const RoomRecord& r : records) {
    const scene::LayoutStats& st = r.stats;
    absl::StrAppend(&s, first ? "" : ",", "{\"file\":", Quote(r.file),
                    ",\"room\":", Quote(r.room_id), ",\"layout_index\":", r.layout_index,
                    ",\"ok\":", r.ok ? "true" : "false");
    if (!r.ok) absl::StrAppend(&s, ",\"error\":", Quote(r.error));
    absl::StrAppend(&s, ",\"objects\":", r.objects, ",\"crowding\":", Num(st.crowding),
                    ",\"groups\":", st.groups, ",\"groups_discarded\":", st.groups_discarded,
                    ",\"objects_discarded\":", st.objects_discarded,
                    ",\"poses_tried\":", st.poses_tried, ",\"hyper_used\":", st.hyper_used,
                    ",\"hyper_missing\":", st.hyper_missing,
                    ",\"hyper_fallback\":", st.hyper_fallback,
                    ",\"grouping_us\":", with_timing ? st.grouping_us : 0,
                    ",\"prior_fetch_us\":", with_timing ? st.prior_fetch_us : 0,
                    ",\"sampling_us\":", with_timing ? st.sampling_us : 0,
                    ",\"arranging_us\":", with_timing ? st.arranging_us : 0,
                    ",\"total_us\":", with_timing ? st.total_us : 0, "}");
    first = false;
  }
  absl::StrAppend(&s, "]}\n");
  return s;
}

RecordTotals Totals(absl::Span<const RoomRecord> records) {
  RecordTotals totals;
  for (const RoomRecord& r : records) {
    totals.objects += r.objects;
    if (!r.ok) continue;
    ++totals.rooms_ok;
    totals.objects_discarded += r.stats.objects_discarded;
  }
  return totals;
}

std::string CrowdingTable(absl::Span<const CrowdingBucket> buckets) {
  std::string out = absl::StrFormat("%-16s %6s %6s %9s %8s %8s %8s %8s\n", "crowding", "rooms",
                                    "ok", "discarded", "p50 ms", "p90 ms", "p99 ms", "max ms");
  for (const CrowdingBucket& b : buckets) {
    absl::StrAppendFormat(&out, "[%.1f, %.1f)       %6d %6d %9d %8.3f %8.3f %8.3f %8.3f\n",
                          b.crowding_lo, b.crowding_hi, b.rooms, b.rooms_ok, b.objects_discarded,
                          b.p50_ms, b.p90_ms, b.p99_ms, b.max_ms);
  }
  return out;
}

}  // namespace hl::layout
