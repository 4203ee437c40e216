#include "core/priors/relative_poses.h"

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "core/base/parallel.h"
#include "core/geometry/geometry.h"
#include "tbb/blocked_range.h"

namespace hl::priors {
namespace {

// One sample before merging; the model ids point into the catalog (stable while it lives).
struct Sample {
  const std::string* dominant;
  const std::string* secondary;
  RelativePose pose;
};

struct RoomSamples {
  std::vector<Sample> samples;
  size_t objects = 0;
  size_t unknown = 0;
};

RoomSamples ExtractRoom(const scene::Room& room, const scene::ModelCatalog& catalog,
                        double max_distance) {
  RoomSamples out;
  const size_t n = room.objects.size();
  std::vector<const scene::Model*> models(n, nullptr);
  for (size_t i = 0; i < n; ++i) {
    models[i] = catalog.Find(room.objects[i].model_id);
    ++out.objects;
    if (models[i] == nullptr) ++out.unknown;
  }
  const double max_sq = max_distance * max_distance;
  for (size_t a = 0; a < n; ++a) {
    if (models[a] == nullptr || !models[a]->dominant) continue;
    const scene::Object& oa = room.objects[a];
    for (size_t b = 0; b < n; ++b) {
      if (b == a || models[b] == nullptr) continue;
      const scene::Object& ob = room.objects[b];
      const double dx = ob.transform.x - oa.transform.x;
      const double dz = ob.transform.z - oa.transform.z;
      if (dx * dx + dz * dz > max_sq) continue;
      out.samples.push_back({&models[a]->id, &models[b]->id, RelativePoseOf(oa, ob)});
    }
  }
  return out;
}

}  // namespace

RelativePose RelativePoseOf(const scene::Object& dominant, const scene::Object& secondary) {
  const scene::Transform& a = dominant.transform;
  const scene::Transform& b = secondary.transform;
  const geometry::Vec2 p = geometry::Rotate({b.x - a.x, b.z - a.z}, -a.theta);
  return {p.x / dominant.scale.x, (b.y - a.y) / dominant.scale.y, p.z / dominant.scale.z,
          geometry::WrapAngle(b.theta - a.theta)};
}

RelativePoseSet ExtractRelativePoses(absl::Span<const scene::Room* const> rooms,
                                     const scene::ModelCatalog& catalog,
                                     const RelativePoseOptions& options) {
  std::vector<RoomSamples> per_room(rooms.size());
  hl::base::ParallelFor(
      tbb::blocked_range<size_t>(0, rooms.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          per_room[i] = ExtractRoom(*rooms[i], catalog, options.max_pair_distance_m);
        }
      });

  RelativePoseSet out;
  out.stats.rooms = rooms.size();
  // Merge in room order. The map is only a lookup: output order comes from sorting its keys.
  using Key = std::pair<const std::string*, const std::string*>;
  absl::flat_hash_map<Key, std::vector<RelativePose>> by_pair;
  for (RoomSamples& room : per_room) {
    out.stats.objects += room.objects;
    out.stats.objects_unknown_model += room.unknown;
    out.stats.object_pairs += room.samples.size();
    for (const Sample& s : room.samples) by_pair[Key{s.dominant, s.secondary}].push_back(s.pose);
    room = {};
  }
  out.stats.model_pairs = by_pair.size();

  std::vector<Key> keys;
  keys.reserve(by_pair.size());
  for (const auto& [key, poses] : by_pair) {
    if (poses.size() >= options.min_support) {
      keys.push_back(key);
    } else {
      ++out.stats.model_pairs_below_support;
    }
  }
  std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) {
    return std::tie(*x.first, *x.second) < std::tie(*y.first, *y.second);
  });
  out.pairs.reserve(keys.size());
  for (const Key& key : keys) {
    PairwisePriors pair;
    pair.dominant = *key.first;
    pair.secondary = *key.second;
    pair.poses = std::move(by_pair[key]);
    pair.samples_kept = static_cast<uint32_t>(pair.poses.size());
    out.pairs.push_back(std::move(pair));
  }
  return out;
}

RelativePoseSet ExtractRelativePoses(absl::Span<const scene::Room> rooms,
                                     const scene::ModelCatalog& catalog,
                                     const RelativePoseOptions& options) {
  std::vector<const scene::Room*> pointers;
  pointers.reserve(rooms.size());
  for (const scene::Room& room : rooms) pointers.push_back(&room);
  return ExtractRelativePoses(pointers, catalog, options);
}

}  // namespace hl::priors
