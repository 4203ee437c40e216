// Tiers from the data (design 2): what a model's placed instances show about the layer it lives
// on, for catalogs that do not say (3D-FRONT imports). Pure functions over value types.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/scene/scene.h"

namespace hl::scene {

// The tier one placed object shows, given every object's model-space box (`boxes`, parallel to
// room.objects; nullopt when unknown): a thin box on the floor is a rug; a box whose bottom rests
// (within 3 cm) on the top of another box under its centre is surface; a box whose top is within
// 0.3 m of the ceiling and whose bottom is 1.5 m or higher is ceiling; a box whose bottom is 0.3 m
// or higher, within 0.15 m of a wall, is wall; one floating in the open above 1.5 m is ceiling;
// else floor. nullopt when the object's own box is unknown.
std::optional<Tier> ObservedTier(const Room& room, const std::vector<std::optional<Aabb3>>& boxes,
                                 size_t object);

// Per model seen in `rooms` (boxes from `catalog`, else the object's own): the tier most of its
// instances show (ties: the lower tier). Sorted by model id.
std::vector<std::pair<std::string, Tier>> TiersFromRooms(const std::vector<const Room*>& rooms,
                                                         const ModelCatalog& catalog);

}  // namespace hl::scene
