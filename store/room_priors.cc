#include "store/room_priors.h"

#include <algorithm>

#include "core/base/status_macros.h"

namespace hl::store {

absl::StatusOr<RoomPriors> FetchRoomPriors(const priors::PriorSource& source,
                                           absl::Span<const std::string> model_ids,
                                           absl::Span<const priors::HyperKey> hyper_keys) {
  RoomPriors out;
  out.version = source.version();
  out.model_ids.assign(model_ids.begin(), model_ids.end());
  std::sort(out.model_ids.begin(), out.model_ids.end());
  out.model_ids.erase(std::unique(out.model_ids.begin(), out.model_ids.end()), out.model_ids.end());
  for (const auto& id : out.model_ids) {
    HL_ASSIGN_OR_RETURN(auto model, source.GetModel(id));
    if (model) out.models.push_back(std::move(model));
    HL_ASSIGN_OR_RETURN(auto wall, source.GetWall(id));
    if (wall) out.walls.push_back(std::move(wall));
    HL_ASSIGN_OR_RETURN(auto secondaries, source.GetSecondaries(id));
    if (!secondaries) secondaries = std::make_shared<const std::vector<std::string>>();
    for (const auto& secondary : *secondaries) {
      if (!std::binary_search(out.model_ids.begin(), out.model_ids.end(), secondary)) continue;
      HL_ASSIGN_OR_RETURN(auto pairwise, source.GetPairwise(id, secondary));
      if (pairwise) out.pairwise.push_back(std::move(pairwise));
      HL_ASSIGN_OR_RETURN(auto chains, source.GetChains(id, secondary));
      if (chains) out.chains.push_back(std::move(chains));
    }
    out.secondaries.emplace_back(id, std::move(secondaries));
  }
  for (const auto& key : hyper_keys) {
    out.hyper_keys.push_back(priors::HyperKey::Make(key.dominant, key.secondaries));
    HL_ASSIGN_OR_RETURN(auto relation, source.GetHyper(out.hyper_keys.back()));
    if (relation) out.hyper.push_back(std::move(relation));
  }
  return out;
}

}  // namespace hl::store
