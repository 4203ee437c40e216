// Model catalog JSON in the reference system's catalog format (tests/data/reference/models.json
// is a sample):
//   {"<model id>": {"category": "Bed", "bbox": {"min": [x, y, z], "max": [x, y, z]},
//                   "tier": "floor", "dominant": true}, ...}
// bbox is the model-space AABB at scale 1 [m]. `tier` (rug|floor|surface|wall|ceiling) and
// `dominant` are optional and override the category defaults (scene::DefaultTierForCategory,
// scene::DefaultDominantForCategory). Pure functions, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/base/env.h"
#include "core/scene/scene.h"

namespace hl::formats {

struct CatalogReadResult {
  scene::ModelCatalog catalog;
  // One InvalidArgument per skipped entry: "file 'models.json': model '12': bbox.min: ...".
  std::vector<absl::Status> errors;
};

// InvalidArgument naming `name` when the text is not JSON or not an object; bad entries are
// skipped and reported in CatalogReadResult::errors.
[[nodiscard]] absl::StatusOr<CatalogReadResult> ParseModelCatalog(absl::string_view json_text,
                                                                  absl::string_view name);
// Reads `path` (errors name its basename).
[[nodiscard]] absl::StatusOr<CatalogReadResult> ReadModelCatalog(
    const std::string& path, base::Env* env = base::Env::Default());

// The catalog as JSON, ids ascending, every entry with category, bbox, tier and dominant.
// Deterministic; ParseModelCatalog reads it back exactly.
std::string WriteModelCatalog(const scene::ModelCatalog& catalog);

}  // namespace hl::formats
