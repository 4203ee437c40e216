#include "core/layout/in_process.h"

#include <memory>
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

namespace {

// `base` with the relations a sink could not store (a store whose disk is full): the room is laid
// out with them all the same, as it would be once they are stored.
class WithUnstoredRelations final : public priors::ForwardingPriorSource {
 public:
  WithUnstoredRelations(const priors::PriorSource& base,
                        std::vector<std::shared_ptr<const priors::HyperRelation>> relations)
      : ForwardingPriorSource(base), relations_(std::move(relations)) {}

  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override {
    for (const auto& relation : relations_) {
      if (relation->key == key) return relation;
    }
    return base().GetHyper(key);
  }

 private:
  const std::vector<std::shared_ptr<const priors::HyperRelation>> relations_;
};

}  // namespace

absl::StatusOr<scene::RoomLayout> LayoutRoomInProcess(
    const scene::Room& room, const priors::PriorSource& source, priors::PriorSink* sink,
    const LayoutOptions& options, const priors::HyperOptions& hyper_options, uint64_t seed) {
  HL_ASSIGN_OR_RETURN(LayoutOutcome outcome, LayoutRoom(room, source, options, seed));
  if (outcome.missing_hyper.empty()) return std::move(outcome.layout);
  if (sink != nullptr) {
    // A relation the sink cannot take now (UNAVAILABLE, RESOURCE_EXHAUSTED: a store without room
    // on its disk) is used unstored: the room's layout is the same, and the next run generates the
    // relation again.
    std::vector<std::shared_ptr<const priors::HyperRelation>> unstored;
    for (const priors::HyperKey& key : outcome.missing_hyper) {
      HL_ASSIGN_OR_RETURN(priors::HyperRelation relation,
                          priors::GenerateHyperRelation(key, source, hyper_options,
                                                        HyperSeed(key, source.version())));
      relation.prior_version = source.version();
      const absl::Status put = sink->PutHyper(relation);
      if (absl::IsUnavailable(put) || absl::IsResourceExhausted(put)) {
        unstored.push_back(std::make_shared<const priors::HyperRelation>(std::move(relation)));
      } else if (!put.ok()) {
        return put;
      }
    }
    const WithUnstoredRelations with_unstored(source, std::move(unstored));
    HL_ASSIGN_OR_RETURN(outcome, LayoutRoom(room, with_unstored, options, seed));
    if (outcome.missing_hyper.empty()) return std::move(outcome.layout);
  }
  std::vector<std::string> keys;
  for (const auto& k : outcome.missing_hyper) keys.push_back(k.Encode());
  return absl::FailedPreconditionError(
      absl::StrFormat("room '%s': hyper-relations missing: %s", room.id, absl::StrJoin(keys, " ")));
}

}  // namespace hl::layout
