#include "core/priors/wall_priors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/geometry/geometry.h"
#include "tbb/blocked_range.h"

namespace hl::priors {
namespace {

struct ModelSample {
  const std::string* model;
  WallSample sample;
};

}  // namespace

std::optional<WallSample> WallSampleOf(const scene::Room& room, const scene::Object& dominant,
                                       const scene::Aabb3& bbox) {
  const geometry::Polygon& shape = room.shape;
  if (shape.size() < 3) return std::nullopt;
  const geometry::Obb box = scene::Footprint(bbox, dominant.scale, dominant.transform);
  const geometry::Vec2 back = box.center - box.AxisZ() * box.half.z;
  size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < shape.size(); ++e) {
    const double d = geometry::DistanceToSegment(back, shape.EdgeStart(e), shape.EdgeEnd(e));
    if (d < best) {
      best = d;
      nearest = e;
    }
  }
  const geometry::Vec2 n = shape.InwardNormal(nearest);
  WallSample sample;
  sample.distance = geometry::Contains(shape, back) ? best : 0;
  sample.orientation = geometry::WrapAngle(dominant.transform.theta - std::atan2(n.x, n.z));
  return sample;
}

std::vector<WallPriors> ExtractWallPriors(absl::Span<const scene::Room* const> rooms,
                                          const scene::ModelCatalog& catalog,
                                          const WallPriorOptions& options) {
  std::vector<std::vector<ModelSample>> per_room(rooms.size());
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, rooms.size(), 16),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            const scene::Room& room = *rooms[i];
                            for (const scene::Object& object : room.objects) {
                              const scene::Model* model = catalog.Find(object.model_id);
                              if (model == nullptr || !model->dominant) continue;
                              if (auto s = WallSampleOf(room, object, model->bbox)) {
                                per_room[i].push_back({&model->id, *s});
                              }
                            }
                          }
                        });

  // Ordered by model id; samples appended in room order.
  std::map<std::string, std::vector<WallSample>> by_model;
  for (const auto& samples : per_room) {
    for (const ModelSample& s : samples) by_model[*s.model].push_back(s.sample);
  }

  std::vector<WallPriors> out;
  out.reserve(by_model.size());
  for (auto& [model, samples] : by_model) {
    WallPriors priors;
    priors.model = model;
    const size_t cap = options.max_wall_samples;
    if (cap == 0 || samples.size() <= cap) {
      priors.samples = std::move(samples);
    } else {
      // Partial Fisher-Yates picks `cap` distinct indices; sorting them keeps corpus order.
      base::Rng rng(base::HashCombine(options.seed, base::HashString(model)));
      std::vector<uint32_t> index(samples.size());
      for (size_t i = 0; i < index.size(); ++i) index[i] = static_cast<uint32_t>(i);
      for (size_t i = 0; i < cap; ++i) {
        std::swap(index[i], index[i + rng.Below(index.size() - i)]);
      }
      index.resize(cap);
      std::sort(index.begin(), index.end());
      priors.samples.reserve(cap);
      for (uint32_t i : index) priors.samples.push_back(samples[i]);
    }
    out.push_back(std::move(priors));
  }
  return out;
}

std::vector<WallPriors> ExtractWallPriors(absl::Span<const scene::Room> rooms,
                                          const scene::ModelCatalog& catalog,
                                          const WallPriorOptions& options) {
  std::vector<const scene::Room*> pointers;
  pointers.reserve(rooms.size());
  for (const scene::Room& room : rooms) pointers.push_back(&room);
  return ExtractWallPriors(pointers, catalog, options);
}

}  // namespace hl::priors
