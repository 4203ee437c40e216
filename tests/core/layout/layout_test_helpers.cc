#include "tests/core/layout/layout_test_helpers.h"

#include <algorithm>
#include <cstring>

#include "core/base/random.h"

namespace hl::layout::testing {

void FakePriors::AddModel(scene::Model model) {
  std::string id = model.id;
  models_[id] = std::make_shared<const scene::Model>(std::move(model));
}

void FakePriors::AddPairwise(const std::string& dominant, const std::string& secondary,
                             std::vector<scene::Transform> poses) {
  auto p = std::make_shared<priors::PairwisePriors>();
  p->dominant = dominant;
  p->secondary = secondary;
  p->poses = std::move(poses);
  p->samples_kept = static_cast<uint32_t>(p->poses.size());
  pairwise_[{dominant, secondary}] = p;
  auto& list = secondaries_[dominant];
  if (list == nullptr) list = std::make_shared<std::vector<std::string>>();
  if (std::find(list->begin(), list->end(), secondary) == list->end()) list->push_back(secondary);
  std::sort(list->begin(), list->end());
}

void FakePriors::AddChains(const std::string& dominant, const std::string& secondary,
                           std::vector<std::vector<uint32_t>> chains) {
  auto c = std::make_shared<priors::PatternChains>();
  c->dominant = dominant;
  c->secondary = secondary;
  c->chains = std::move(chains);
  chains_[{dominant, secondary}] = c;
}

void FakePriors::AddHyper(priors::HyperRelation relation) {
  std::string key = relation.key.Encode();
  hyper_[key] = std::make_shared<const priors::HyperRelation>(std::move(relation));
}

void FakePriors::AddWall(const std::string& model, std::vector<priors::WallSample> samples) {
  auto w = std::make_shared<priors::WallPriors>();
  w->model = model;
  w->samples = std::move(samples);
  wall_[model] = w;
}

absl::StatusOr<std::shared_ptr<const scene::Model>> FakePriors::GetModel(
    absl::string_view id) const {
  auto it = models_.find(std::string(id));
  return it == models_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> FakePriors::GetSecondaries(
    absl::string_view dominant) const {
  auto it = secondaries_.find(std::string(dominant));
  if (it == secondaries_.end()) return std::shared_ptr<const std::vector<std::string>>();
  return std::shared_ptr<const std::vector<std::string>>(it->second);
}

absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> FakePriors::GetPairwise(
    absl::string_view dominant, absl::string_view secondary) const {
  auto it = pairwise_.find({std::string(dominant), std::string(secondary)});
  return it == pairwise_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::PatternChains>> FakePriors::GetChains(
    absl::string_view dominant, absl::string_view secondary) const {
  auto it = chains_.find({std::string(dominant), std::string(secondary)});
  return it == chains_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> FakePriors::GetHyper(
    const priors::HyperKey& key) const {
  ++hyper_reads_;
  auto it = hyper_.find(key.Encode());
  return it == hyper_.end() ? nullptr : it->second;
}

absl::StatusOr<std::shared_ptr<const priors::WallPriors>> FakePriors::GetWall(
    absl::string_view dominant) const {
  auto it = wall_.find(std::string(dominant));
  return it == wall_.end() ? nullptr : it->second;
}

scene::Model MakeModel(const std::string& id, const std::string& category, double width,
                       double height, double depth, scene::Tier tier, bool dominant) {
  scene::Model m;
  m.id = id;
  m.category = category;
  m.bbox = {{-width / 2, 0, -depth / 2}, {width / 2, height, depth / 2}};
  m.tier = tier;
  m.dominant = dominant;
  return m;
}

scene::Room RectRoom(const std::string& id, double width, double depth) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon({{0, 0}, {width, 0}, {width, depth}, {0, depth}});
  return room;
}

scene::Room LRoom(const std::string& id, double width, double depth, double cut_w, double cut_d) {
  scene::Room room;
  room.id = id;
  room.shape = geometry::Polygon({{0, 0},
                                  {width, 0},
                                  {width, depth - cut_d},
                                  {width - cut_w, depth - cut_d},
                                  {width - cut_w, depth},
                                  {0, depth}});
  return room;
}

scene::Opening Door(const std::string& id, double x0, double z0, double x1, double z1,
                    double height) {
  return {id, scene::OpeningKind::kDoor, {{x0, 0, z0}, {x1, height, z1}}};
}

scene::Opening Window(const std::string& id, double x0, double z0, double x1, double z1,
                      double bottom, double top) {
  return {id, scene::OpeningKind::kWindow, {{x0, bottom, z0}, {x1, top, z1}}};
}

scene::Object Obj(const std::string& id, const std::string& model) {
  scene::Object o;
  o.id = id;
  o.model_id = model;
  return o;
}

geometry::Obb LaidOutFootprint(const scene::Room& room, const scene::RoomLayout& layout, size_t i) {
  return scene::Footprint(layout.objects[i].local_bbox, room.objects[i].scale,
                          layout.objects[i].transform);
}

uint64_t HashLayout(const scene::RoomLayout& layout) {
  uint64_t h = base::HashString(layout.room_id);
  auto mix = [&](double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = base::HashCombine(h, bits);
  };
  for (const scene::ObjectLayout& o : layout.objects) {
    h = base::HashCombine(h, base::HashString(o.object_id));
    mix(o.transform.x);
    mix(o.transform.y);
    mix(o.transform.z);
    mix(o.transform.theta);
    h = base::HashCombine(h, (o.placed ? 1u : 0u) + 2u * static_cast<uint64_t>(o.group_id + 1));
    h = base::HashCombine(h, base::HashString(o.parent_id));
  }
  h = base::HashCombine(h, static_cast<uint64_t>(layout.stats.poses_tried));
  return h;
}

}  // namespace hl::layout::testing
