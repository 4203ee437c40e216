// Writing a run's report and guarding its output folder (`run`, `layout` and `submit`).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "report/index_html.h"

namespace hl::report {

// What a run writes into its output folder: PrepareOutDir clears exactly these.
inline constexpr const char* kRunOutputs[] = {
    "index.html", "report.js", "report.css", "vendor",       "layouts",
    "previews",   "scenes",    "stats.json", "errors.jsonl", ".submit"};

// An output folder for a new run: one that does not exist or is empty is fine; a folder with
// anything in it is FailedPrecondition naming it (a new run would leave old files beside its
// own) unless `overwrite`, which removes the kRunOutputs entries and keeps everything else.
// Errors removing are Unavailable naming the path.
[[nodiscard]] absl::Status PrepareOutDir(const std::string& out_dir, bool overwrite);

// Writes `out_dir`/index.html (IndexHtml of `page`) and the files it loads (Assets()).
// Unavailable naming the path when a file cannot be written.
[[nodiscard]] absl::Status WriteReport(const std::string& out_dir, const IndexPage& page);

}  // namespace hl::report
