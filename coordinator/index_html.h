// out/index.html of `hyperlayout run` (design 6): the previews and latency against crowding degree
// as an inline SVG plot; one self-contained page, readable offline.
#pragma once

#include <string>
#include <vector>

#include "core/layout/crowding_stats.h"

namespace hl::coordinator {

struct IndexPage {
  std::string title = "hyperlayout";
  std::vector<layout::RoomRecord> records;  // every room layout of the run
  int layouts_per_room = 1;
  double seconds = 0;  // wall time of the layout job [s]
  int workers = 0;
  std::string summary;  // one line shown under the title
};

// Pure and deterministic for the same page.
std::string IndexHtml(const IndexPage& page);

}  // namespace hl::coordinator
