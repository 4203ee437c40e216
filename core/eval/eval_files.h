// `hyperlayout eval`: metrics of layout files against their input rooms.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/base/env.h"
#include "core/eval/metrics.h"
#include "core/scene/scene.h"

namespace hl::eval {

// The layout fields of an SK document written by `hyperlayout layout` (translate/rotate, placed,
// groupId, parentId, localBbox), one RoomLayout per room that has them, objects in objList order.
// An object without a `placed` member counts as placed: a ground-truth scene is evaluated as the
// layout it is.
// InvalidArgument naming `name` for text that is not an SK document.
[[nodiscard]] absl::StatusOr<std::vector<scene::RoomLayout>> ParseSkLayouts(
    absl::string_view json_text, absl::string_view name);

struct EvalReport {
  std::vector<RoomMetrics> rooms;   // in input order (files sorted by name)
  std::vector<std::string> errors;  // rooms that could not be evaluated, and why
  TotalMetrics total;
  // Input objects whose model the catalog (if any) does not know and that carry no box (their size
  // then comes from the layout output) or no category (their tier then from their height).
  int objects_without_box = 0;
  int objects_without_category = 0;
};

// Evaluates every room of `input` (an SK file, a folder of them, or a .jsonl file of them, as
// formats::DatasetReader reads it) against `output_dir`/layouts/<same file name> (of a .jsonl
// file's line N: <file>.lineN.json, as `layout` names it). `catalog` may be null. Errors: NotFound
// for a missing input; per-room problems go to EvalReport::errors.
[[nodiscard]] absl::StatusOr<EvalReport> EvaluateFiles(const std::string& input,
                                                       const std::string& output_dir,
                                                       const scene::ModelCatalog* catalog,
                                                       const EvalOptions& options = {},
                                                       base::Env* env = base::Env::Default());

std::string ReportJson(const EvalReport& report);
std::string ReportText(const EvalReport& report);

}  // namespace hl::eval
