#include "tests/store/store_test_helpers.h"

#include "tests/testing/scene_builders.h"

namespace hl::store::testing {

std::vector<scene::Model> DeskChairLampModels() {
  using ::hl::testing::MakeModel;
  return {MakeModel("desk", "Desk", {1.2, 0.75, 0.7}, scene::Tier::kFloor, true),
          MakeModel("chair", "Chair", {0.5, 0.75, 0.5}),
          MakeModel("lamp", "Lamp", {0.2, 0.75, 0.2})};
}

priors::PairwisePriors MakePairwise(const std::string& dominant, const std::string& secondary,
                                    int n, uint32_t removed) {
  priors::PairwisePriors p;
  p.dominant = dominant;
  p.secondary = secondary;
  for (int i = 0; i < n; ++i) p.poses.push_back({0.1 * i, 0.0, -0.5, 0.01 * i});
  p.samples_kept = static_cast<uint32_t>(n);
  p.samples_removed = removed;
  return p;
}

priors::PatternChains MakeChains(const std::string& dominant, const std::string& secondary) {
  priors::PatternChains c;
  c.dominant = dominant;
  c.secondary = secondary;
  c.chains = {{0, 2, 4}, {1, 3}, {2}};
  return c;
}

priors::WallPriors MakeWall(const std::string& model, int n) {
  priors::WallPriors w;
  w.model = model;
  for (int i = 0; i < n; ++i) w.samples.push_back({0.05 * i, -0.1 * i});
  return w;
}

}  // namespace hl::store::testing
