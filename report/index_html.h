// out/index.html, the report of `run`, `layout` and `submit` (design 6): the previews, latency
// against crowding degree as an inline SVG plot, the stats by crowding degree, and a 3D view of
// each room (report/report.js with Three.js, files beside the page: it works offline).
#pragma once

#include <string>
#include <vector>

#include "core/layout/crowding_stats.h"

namespace hl::report {

struct IndexPage {
  std::string title = "hyperlayout";
  std::vector<layout::RoomRecord> records;  // every room layout of the run
  int layouts_per_room = 1;
  double seconds = 0;  // wall time of the layout job [s]
  int workers = 0;
  std::string summary;   // one line shown under the title
  bool previews = true;  // previews/ and scenes/ were written: figures show them
};

// Pure and deterministic for the same page. Each laid-out room is a figure with its preview and
// data-scene="scenes/<stem>.js"; the page loads report.css, vendor/three.min.js,
// vendor/OrbitControls.js and report.js from its own folder (WriteReport writes them).
std::string IndexHtml(const IndexPage& page);

}  // namespace hl::report
