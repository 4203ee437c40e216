// The files the report page loads from its own folder, built into the binary so that a report is
// complete wherever it is written: Three.js and its orbit controls (Debian's libjs-three, with its
// copyright file) and the page's own report.js and report.css.
#pragma once

#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace hl::report {

struct Asset {
  absl::string_view path;  // relative to the report's folder, e.g. "vendor/three.min.js"
  absl::string_view content;
};

absl::Span<const Asset> Assets();

}  // namespace hl::report
