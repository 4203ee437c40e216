// Helpers shared by the fuzz targets (tests/fuzz/*_fuzz.cc).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "core/scene/scene.h"

namespace hl::fuzz {

inline absl::string_view AsText(const uint8_t* data, size_t size) {
  return absl::string_view(reinterpret_cast<const char*>(data), size);
}

// Splits `text` at every line "%%%" (the separator of multi-file inputs).
inline std::vector<absl::string_view> SplitRecords(absl::string_view text) {
  std::vector<absl::string_view> out;
  constexpr absl::string_view kSep = "\n%%%\n";
  while (true) {
    const size_t at = text.find(kSep);
    if (at == absl::string_view::npos) break;
    out.push_back(text.substr(0, at));
    text.remove_prefix(at + kSep.size());
  }
  out.push_back(text);
  return out;
}

// A layout of `room` as the engine would hand it to the SK writer: every object placed, the odd
// ones moved and turned (so that the writer both keeps and rewrites poses), all in one group.
inline scene::RoomLayout LayoutOf(const scene::Room& room) {
  scene::RoomLayout layout;
  layout.room_id = room.id;
  layout.seed = 7;
  for (size_t i = 0; i < room.objects.size(); ++i) {
    const scene::Object& o = room.objects[i];
    scene::ObjectLayout& ol = layout.objects.emplace_back();
    ol.object_id = o.id;
    ol.transform = o.transform;
    if (i % 2 == 1) {
      ol.transform.x += 0.25;
      ol.transform.theta += 1.5;
    }
    ol.placed = i % 3 != 2;
    ol.group_id = 0;
    if (i > 0) ol.parent_id = room.objects[0].id;
    ol.local_bbox = o.local_bbox.value_or(scene::Aabb3{{-0.5, 0, -0.5}, {0.5, 1, 0.5}});
  }
  layout.stats.groups = 1;
  layout.stats.crowding = 0.5;
  return layout;
}

// Aborts (a fuzzer finding) when `ok` is false.
inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz check failed: %s\n", what);
    std::abort();
  }
}

}  // namespace hl::fuzz
