#include "report/index_html.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/render/svg.h"
#include "pipeline/batch.h"

namespace hl::report {
namespace {

// Latency [ms] against crowding degree: one dot per room, p50 and p90 per 0.1 bucket as lines.
std::string LatencyPlot(const std::vector<layout::RoomRecord>& records) {
  const double width = 720, height = 360, left = 60, right = 20, top = 20, bottom = 50;
  double max_crowding = 0.1, max_ms = 0.1;
  for (const auto& r : records) {
    if (!r.ok) continue;
    max_crowding = std::max(max_crowding, r.stats.crowding);
    max_ms = std::max(max_ms, static_cast<double>(r.stats.total_us) / 1000.0);
  }
  max_crowding = std::ceil(max_crowding * 10) / 10;
  const auto x = [&](double c) { return left + (width - left - right) * c / max_crowding; };
  const auto y = [&](double ms) { return height - bottom - (height - top - bottom) * ms / max_ms; };
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f "
      "%.0f\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n",
      width, height, width, height);
  absl::StrAppendFormat(&svg,
                        "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" fill=\"#fff\"/>\n",
                        width, height);
  // Axes with ticks.
  absl::StrAppendFormat(&svg,
                        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\"/>\n",
                        left, y(0), width - right, y(0));
  absl::StrAppendFormat(&svg,
                        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#000\"/>\n",
                        left, y(0), left, top);
  for (int i = 0; i <= static_cast<int>(std::lround(max_crowding * 10)); ++i) {
    const double c = i / 10.0;
    absl::StrAppendFormat(&svg, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%.1f</text>\n",
                          x(c), y(0) + 16, c);
  }
  for (int i = 0; i <= 4; ++i) {
    const double ms = max_ms * i / 4;
    absl::StrAppendFormat(&svg, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.2f</text>\n",
                          left - 6, y(ms) + 4, ms);
    absl::StrAppendFormat(
        &svg, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", left,
        y(ms), width - right, y(ms));
  }
  absl::StrAppendFormat(
      &svg, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">crowding degree</text>\n",
      (left + width - right) / 2, height - 12);
  absl::StrAppendFormat(
      &svg,
      "<text x=\"14\" y=\"%.1f\" text-anchor=\"middle\" transform=\"rotate(-90 14 %.1f)\">"
      "engine time per room [ms]</text>\n",
      (top + height - bottom) / 2, (top + height - bottom) / 2);
  for (const auto& r : records) {
    if (!r.ok) continue;
    absl::StrAppendFormat(
        &svg, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"2\" fill=\"#3b6fb6\" fill-opacity=\"0.45\"/>\n",
        x(r.stats.crowding), y(static_cast<double>(r.stats.total_us) / 1000.0));
  }
  const std::vector<layout::CrowdingBucket> buckets = layout::BucketByCrowding(records);
  for (const auto& [name, colour, pick] :
       {std::tuple{"p50", "#d9480f", 0}, std::tuple{"p90", "#2b8a3e", 1}}) {
    std::string points;
    for (const auto& b : buckets) {
      const double ms = pick == 0 ? b.p50_ms : b.p90_ms;
      absl::StrAppendFormat(&points, "%.1f,%.1f ", x((b.crowding_lo + b.crowding_hi) / 2), y(ms));
    }
    absl::StrAppendFormat(
        &svg, "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" stroke-width=\"2\"/>\n", points,
        colour);
    absl::StrAppendFormat(&svg, "<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\">%s</text>\n",
                          width - right - 40, top + (pick == 0 ? 12 : 28), colour, name);
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace

std::string IndexHtml(const IndexPage& page) {
  std::string html =
      absl::StrCat("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>",
                   render::EscapeXml(page.title),
                   "</title>\n<link rel=\"stylesheet\" href=\"report.css\">\n</head>\n<body>\n<h1>",
                   render::EscapeXml(page.title), "</h1>\n<p>", render::EscapeXml(page.summary),
                   "</p>\n<h2>Latency against crowding degree</h2>\n", LatencyPlot(page.records));
  html +=
      "<h2>Stats by crowding degree</h2>\n<table>\n<tr><th>crowding</th><th>rooms</th><th>ok</th>"
      "<th>objects discarded</th><th>p50 ms</th><th>p90 ms</th><th>p99 ms</th><th>max "
      "ms</th></tr>\n";
  for (const auto& b : layout::BucketByCrowding(page.records)) {
    absl::StrAppendFormat(
        &html,
        "<tr><td>[%.1f, %.1f)</td><td>%d</td><td>%d</td><td>%d</td><td>%.3f</td><td>%.3f</td>"
        "<td>%.3f</td><td>%.3f</td></tr>\n",
        b.crowding_lo, b.crowding_hi, b.rooms, b.rooms_ok, b.objects_discarded, b.p50_ms, b.p90_ms,
        b.p99_ms, b.max_ms);
  }
  html += "</table>\n<h2>Layouts</h2>\n<div id=\"legend\"></div>\n<div class=\"grid\">\n";
  for (const auto& r : page.records) {
    if (!r.ok) {
      absl::StrAppendFormat(
          &html, "<figure><figcaption class=\"error\">%s: %s</figcaption></figure>\n",
          render::EscapeXml(r.room_id.empty() ? r.file : r.room_id), render::EscapeXml(r.error));
      continue;
    }
    const std::string caption = absl::StrFormat(
        "%s &middot; crowding %.2f &middot; %.2f ms%s", render::EscapeXml(r.room_id),
        r.stats.crowding, static_cast<double>(r.stats.total_us) / 1000.0,
        r.stats.objects_discarded
            ? absl::StrCat(" &middot; ", r.stats.objects_discarded, " discarded")
            : "");
    if (!page.previews) {
      absl::StrAppendFormat(&html, "<figure><figcaption>%s</figcaption></figure>\n", caption);
      continue;
    }
    const std::string preview = render::EscapeXml(
        pipeline::PreviewFileName(r.file, r.room_id, r.layout_index, page.layouts_per_room));
    const std::string scene = render::EscapeXml(
        pipeline::SceneFileName(r.file, r.room_id, r.layout_index, page.layouts_per_room));
    absl::StrAppendFormat(
        &html,
        "<figure data-scene=\"scenes/%s\" data-room=\"%s\"><a href=\"previews/%s\"><img "
        "loading=\"lazy\" src=\"previews/%s\" alt=\"%s\"></a>"
        "<figcaption>%s <button type=\"button\" class=\"view3d\">3D</button></figcaption>"
        "</figure>\n",
        scene, render::EscapeXml(r.room_id), preview, preview, render::EscapeXml(r.room_id),
        caption);
  }
  html +=
      "</div>\n<div id=\"viewer\" hidden></div>\n"
      "<script src=\"vendor/three.min.js\"></script>\n"
      "<script src=\"vendor/OrbitControls.js\"></script>\n"
      "<script src=\"report.js\"></script>\n</body>\n</html>\n";
  return html;
}

}  // namespace hl::report
