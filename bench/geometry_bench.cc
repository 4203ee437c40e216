// Geometry costs (issue 14): the floor outline of 3D-FRONT's Floor triangles
// (geometry::UnionOutline, Boost.Geometry's union) on random grid floors of 8 to 128 cells (about
// 15 to 230 triangles), and the room-polygon tests the layout and the metrics call per candidate
// pose.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/geometry/outline.h"
#include "tests/core/geometry/grid_floors.h"

namespace {

using hl::geometry::Obb;
using hl::geometry::Polygon;
using hl::geometry::Vec2;

void BM_UnionOutline(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  std::mt19937 rng(static_cast<unsigned>(cells));
  std::vector<hl::geometry_test::GridFloor> floors;
  size_t triangles = 0;
  for (int i = 0; i < 16; ++i) {
    floors.push_back(hl::geometry_test::RandomGridFloor(rng, cells));
    triangles += floors.back().triangles.size();
  }
  for (auto _ : state) {
    for (const auto& f : floors) benchmark::DoNotOptimize(hl::geometry::UnionOutline(f.triangles));
  }
  state.counters["triangles"] = static_cast<double>(triangles) / static_cast<double>(floors.size());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(floors.size()));  // floors
}
BENCHMARK(BM_UnionOutline)->Arg(8)->Arg(32)->Arg(64)->Arg(128);

// A 64-cell room of 0.5 m cells, and 1024 boxes of 0.3-1.5 m (half of them axis-aligned, as most
// of the layout's are) and points at random over its bounds.
struct RoomAndBoxes {
  Polygon room;
  std::vector<Obb> boxes;
  std::vector<Vec2> points;

  RoomAndBoxes() {
    std::mt19937 rng(3);
    room = Polygon(hl::geometry_test::RandomGridFloor(rng, 64).outline);
    const auto b = room.Bounds();
    std::uniform_real_distribution<double> ux(b.min.x, b.max.x), uz(b.min.z, b.max.z);
    std::uniform_real_distribution<double> half(0.15, 0.75), angle(-3.14, 3.14);
    for (int i = 0; i < 1024; ++i) {
      boxes.push_back(
          Obb{{ux(rng), uz(rng)}, {half(rng), half(rng)}, i % 2 == 0 ? 0.0 : angle(rng)});
      points.push_back({ux(rng), uz(rng)});
    }
  }
};

const RoomAndBoxes& Room() {
  static const RoomAndBoxes* r = new RoomAndBoxes();
  return *r;
}

void BM_ContainsBox(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const Obb& box : r.boxes) benchmark::DoNotOptimize(hl::geometry::Contains(r.room, box));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_ContainsBox);

void BM_ContainsPoint(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (Vec2 p : r.points) benchmark::DoNotOptimize(hl::geometry::Contains(r.room, p));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.points.size()));
}
BENCHMARK(BM_ContainsPoint);

void BM_IntersectionArea(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const Obb& box : r.boxes)
      benchmark::DoNotOptimize(hl::geometry::IntersectionArea(r.room, box));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_IntersectionArea);

void BM_Validate(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) benchmark::DoNotOptimize(r.room.Validate());
}
BENCHMARK(BM_Validate);

}  // namespace

BENCHMARK_MAIN();
