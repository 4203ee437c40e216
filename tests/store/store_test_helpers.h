// Hand-built priors for the store tests.
#pragma once

#include <string>
#include <vector>

#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::store::testing {

// A desk (dominant, 1.2 x 0.75 x 0.7 m), a chair (0.5 x 0.75 x 0.5 m) and a lamp
// (0.2 x 0.75 x 0.2 m), floor models with ids "desk", "chair", "lamp".
std::vector<scene::Model> DeskChairLampModels();

// `n` poses on a line, pose i at x = 0.1 i, z = -0.5, theta = 0.01 i.
priors::PairwisePriors MakePairwise(const std::string& dominant, const std::string& secondary,
                                    int n, uint32_t removed = 0);
priors::PatternChains MakeChains(const std::string& dominant, const std::string& secondary);
priors::WallPriors MakeWall(const std::string& model, int n);

}  // namespace hl::store::testing
