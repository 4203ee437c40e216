// Import of the reference system's prior folder (design 2, "pos-orient-3" style):
//   <dominant>.json                 {secondary id: [[x, y, z, theta], ...]}  pairwise priors
//   <dominant>-<secondary>.json     [[prior index, ...], ...]                 pattern chains
//   hyper/<dominant>-<s1_s2_...>.json  [{secondary id: [prior index, ...]}, ...]  hyper-relations
// Samples are the secondary's transform in the dominant's frame. A file is told apart by its
// content (an object: pairwise; a list: chains); a chain file's name is split at the '-' whose
// prefix is a dominant with pairwise priors and whose suffix is one of its secondaries (model ids
// may contain '-'). A hyper file's dominant is the longest such prefix; its members come from the
// entries (a secondary listed with k indices is k copies), which must all name the same multiset.
// Bad entries (a sample with 3 numbers, a NaN, an index out of range, an unknown model id, a file
// that is not JSON) are reported with the file and entry and skipped; the rest is read.
// Pure function, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/base/env.h"
#include "core/priors/prior_types.h"

namespace hl::formats {

struct ReferencePriors {
  std::vector<priors::PairwisePriors> pairwise;  // sorted by (dominant, secondary)
  std::vector<priors::PatternChains> chains;     // sorted by (dominant, secondary)
  std::vector<priors::HyperRelation> hyper;      // sorted by key.Encode(); prior_version 0
  std::vector<absl::Status> errors;              // InvalidArgument naming file and entry
  int skipped = 0;  // entries left out: samples, chains, hyper-priors, whole files
};

// Reads `dir` (and dir/hyper when present). NotFound when `dir` is not a folder.
[[nodiscard]] absl::StatusOr<ReferencePriors> ReadReferencePriors(
    const std::string& dir, base::Env* env = base::Env::Default());

// One file of a prior folder: `name` relative to the folder ("104.json", "hyper/104-a_b.json"; the
// model ids come from its stem) and its content.
struct ReferencePriorFile {
  std::string name;
  std::string text;
};
// The same import from file contents, as ReadReferencePriors does it for a folder whose files
// are `files` (those named "hyper/..." are the hyper folder's; order as given).
[[nodiscard]] ReferencePriors ParseReferencePriors(absl::Span<const ReferencePriorFile> files);

}  // namespace hl::formats
