#include "core/layout/in_process.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"

namespace hl::layout {

uint64_t HyperSeed(const priors::HyperKey& key, uint64_t prior_version) {
  return base::HashCombine(base::HashString(key.Encode()), prior_version);
}

absl::StatusOr<scene::RoomLayout> LayoutRoomInProcess(
    const scene::Room& room, const priors::PriorSource& source, priors::PriorSink* sink,
    const LayoutOptions& options, const priors::HyperOptions& hyper_options, uint64_t seed) {
  HL_ASSIGN_OR_RETURN(LayoutOutcome outcome, LayoutRoom(room, source, options, seed));
  if (outcome.missing_hyper.empty()) return std::move(outcome.layout);
  if (sink != nullptr) {
    for (const priors::HyperKey& key : outcome.missing_hyper) {
      HL_ASSIGN_OR_RETURN(priors::HyperRelation relation,
                          priors::GenerateHyperRelation(key, source, hyper_options,
                                                        HyperSeed(key, source.version())));
      relation.prior_version = source.version();
      HL_RETURN_IF_ERROR(sink->PutHyper(relation));
    }
    HL_ASSIGN_OR_RETURN(outcome, LayoutRoom(room, source, options, seed));
    if (outcome.missing_hyper.empty()) return std::move(outcome.layout);
  }
  std::vector<std::string> keys;
  for (const auto& k : outcome.missing_hyper) keys.push_back(k.Encode());
  return absl::FailedPreconditionError(
      absl::StrFormat("room '%s': hyper-relations missing: %s", room.id, absl::StrJoin(keys, " ")));
}

}  // namespace hl::layout
