// Hand-made priors and tiny rooms for the layout engine's tests.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/priors/prior_source.h"
#include "core/scene/scene.h"

namespace hl::layout::testing {

// A PriorSource over maps filled by the test. Filled before use, then read-only (thread-safe
// reads).
class FakePriors : public priors::PriorSource {
 public:
  void AddModel(scene::Model model);
  void AddPairwise(const std::string& dominant, const std::string& secondary,
                   std::vector<scene::Transform> poses);
  void AddChains(const std::string& dominant, const std::string& secondary,
                 std::vector<std::vector<uint32_t>> chains);
  void AddHyper(priors::HyperRelation relation);
  void AddWall(const std::string& model, std::vector<priors::WallSample> samples);
  int hyper_reads() const { return hyper_reads_; }

  uint64_t version() const override { return 1; }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(absl::string_view id) const override;
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override;
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey& key) const override;
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view dominant) const override;

 private:
  using Pair = std::pair<std::string, std::string>;
  std::map<std::string, std::shared_ptr<const scene::Model>> models_;
  std::map<std::string, std::shared_ptr<std::vector<std::string>>> secondaries_;
  std::map<Pair, std::shared_ptr<const priors::PairwisePriors>> pairwise_;
  std::map<Pair, std::shared_ptr<const priors::PatternChains>> chains_;
  std::map<std::string, std::shared_ptr<const priors::HyperRelation>> hyper_;
  std::map<std::string, std::shared_ptr<const priors::WallPriors>> wall_;
  mutable int hyper_reads_ = 0;  // single-threaded tests only
};

// A model with a box centred on the origin in x and z, standing on y = 0. [m]
scene::Model MakeModel(const std::string& id, const std::string& category, double width,
                       double height, double depth, scene::Tier tier = scene::Tier::kFloor,
                       bool dominant = false);

scene::Room RectRoom(const std::string& id, double width, double depth);
// An L: a width x depth rectangle without its top-right quarter (cut_w x cut_d).
scene::Room LRoom(const std::string& id, double width, double depth, double cut_w, double cut_d);
scene::Opening Door(const std::string& id, double x0, double z0, double x1, double z1,
                    double height = 2.0);
scene::Opening Window(const std::string& id, double x0, double z0, double x1, double z1,
                      double bottom, double top);
scene::Object Obj(const std::string& id, const std::string& model);

// World footprint of layout object `i` of `room`.
geometry::Obb LaidOutFootprint(const scene::Room& room, const scene::RoomLayout& layout, size_t i);
// Hash of every transform and flag of `layout`.
uint64_t HashLayout(const scene::RoomLayout& layout);

}  // namespace hl::layout::testing
