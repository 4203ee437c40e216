// Geometry costs (issue 14): the floor outline of 3D-FRONT's Floor triangles, hand-written edge
// cancelling (formats::OuterBoundary) against Boost.Geometry's union (geometry::UnionOutline), on
// random grid floors of 8 to 128 cells (about 13 to 200 triangles); and the room-polygon tests
// the layout and the metrics call per candidate pose against their Boost.Geometry counterparts.
#include <benchmark/benchmark.h>

#include <boost/geometry/algorithms/area.hpp>
#include <boost/geometry/algorithms/covered_by.hpp>
#include <boost/geometry/algorithms/intersection.hpp>
#include <boost/geometry/algorithms/is_valid.hpp>
#include <random>
#include <vector>

#include "core/formats/front_house.h"
#include "core/geometry/geometry.h"
#include "core/geometry/internal/boost_geometry.h"
#include "core/geometry/outline.h"
#include "tests/core/geometry/grid_floors.h"

namespace {

namespace bg = boost::geometry;
using hl::geometry::Obb;
using hl::geometry::Polygon;
using hl::geometry::Vec2;
using hl::geometry::internal::BoostMultiPolygon;
using hl::geometry::internal::BoostPolygon;

std::vector<hl::geometry_test::GridFloor> Floors(int cells) {
  std::mt19937 rng(static_cast<unsigned>(cells));
  std::vector<hl::geometry_test::GridFloor> floors;
  for (int i = 0; i < 16; ++i) floors.push_back(hl::geometry_test::RandomGridFloor(rng, cells));
  return floors;
}

void SetTriangleCounters(benchmark::State& state,
                         const std::vector<hl::geometry_test::GridFloor>& floors) {
  size_t triangles = 0;
  for (const auto& f : floors) triangles += f.triangles.size();
  state.counters["triangles"] = static_cast<double>(triangles) / static_cast<double>(floors.size());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(floors.size()));
}

void BM_OuterBoundaryHandWritten(benchmark::State& state) {
  const auto floors = Floors(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    for (const auto& f : floors) benchmark::DoNotOptimize(hl::formats::OuterBoundary(f.triangles));
  }
  SetTriangleCounters(state, floors);
}
BENCHMARK(BM_OuterBoundaryHandWritten)->Arg(8)->Arg(32)->Arg(64)->Arg(128);

void BM_UnionOutlineBoost(benchmark::State& state) {
  const auto floors = Floors(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    for (const auto& f : floors) benchmark::DoNotOptimize(hl::geometry::UnionOutline(f.triangles));
  }
  SetTriangleCounters(state, floors);
}
BENCHMARK(BM_UnionOutlineBoost)->Arg(8)->Arg(32)->Arg(64)->Arg(128);

// An L-shaped room, 64 cells of 0.5 m, and 1024 boxes of 0.3-1.5 m at random poses over its
// bounds: what Contains(room, box) sees while the layout tries poses.
struct RoomAndBoxes {
  Polygon room;
  BoostPolygon boost_room;
  std::vector<Obb> boxes;
  std::vector<BoostPolygon> boost_boxes;
  std::vector<Vec2> points;

  RoomAndBoxes() {
    std::mt19937 rng(3);
    room = Polygon(hl::geometry_test::RandomGridFloor(rng, 64).outline);
    boost_room.outer().assign(room.vertices().begin(), room.vertices().end());
    boost_room.outer().push_back(room.vertices().front());
    const auto b = room.Bounds();
    std::uniform_real_distribution<double> ux(b.min.x, b.max.x), uz(b.min.z, b.max.z);
    std::uniform_real_distribution<double> half(0.15, 0.75), angle(-3.14, 3.14);
    for (int i = 0; i < 1024; ++i) {
      const double a = i % 2 == 0 ? 0.0 : angle(rng);  // half axis-aligned, as the layout's are
      boxes.push_back(Obb{{ux(rng), uz(rng)}, {half(rng), half(rng)}, a});
      BoostPolygon p;
      const auto c = boxes.back().Corners();
      p.outer() = {c[0], c[1], c[2], c[3], c[0]};
      boost_boxes.push_back(std::move(p));
      points.push_back({ux(rng), uz(rng)});
    }
  }
};

const RoomAndBoxes& Room() {
  static const RoomAndBoxes* r = new RoomAndBoxes();
  return *r;
}

void BM_ContainsBoxHandWritten(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const Obb& box : r.boxes) benchmark::DoNotOptimize(hl::geometry::Contains(r.room, box));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_ContainsBoxHandWritten);

void BM_ContainsBoxBoostCoveredBy(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const BoostPolygon& box : r.boost_boxes)
      benchmark::DoNotOptimize(bg::covered_by(box, r.boost_room));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_ContainsBoxBoostCoveredBy);

void BM_ContainsPointHandWritten(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (Vec2 p : r.points) benchmark::DoNotOptimize(hl::geometry::Contains(r.room, p));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.points.size()));
}
BENCHMARK(BM_ContainsPointHandWritten);

void BM_ContainsPointBoostCoveredBy(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (Vec2 p : r.points) benchmark::DoNotOptimize(bg::covered_by(p, r.boost_room));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.points.size()));
}
BENCHMARK(BM_ContainsPointBoostCoveredBy);

void BM_IntersectionAreaHandWritten(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const Obb& box : r.boxes)
      benchmark::DoNotOptimize(hl::geometry::IntersectionArea(r.room, box));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_IntersectionAreaHandWritten);

void BM_IntersectionAreaBoost(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) {
    for (const BoostPolygon& box : r.boost_boxes) {
      BoostMultiPolygon out;
      bg::intersection(r.boost_room, box, out);
      benchmark::DoNotOptimize(bg::area(out));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(r.boxes.size()));
}
BENCHMARK(BM_IntersectionAreaBoost);

void BM_ValidateHandWritten(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) benchmark::DoNotOptimize(r.room.Validate());
}
BENCHMARK(BM_ValidateHandWritten);

void BM_ValidateBoostIsValid(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  for (auto _ : state) benchmark::DoNotOptimize(bg::is_valid(r.boost_room));
}
BENCHMARK(BM_ValidateBoostIsValid);

// How often each Boost counterpart disagrees with the hand-written test on these inputs
// (reported as counters; a replacement needs zero).
void BM_Disagreements(benchmark::State& state) {
  const RoomAndBoxes& r = Room();
  int box = 0, point = 0, area_bits = 0;
  double area_max = 0;
  for (auto _ : state) {
    box = point = area_bits = 0;
    area_max = 0;
    for (size_t i = 0; i < r.boxes.size(); ++i) {
      box += hl::geometry::Contains(r.room, r.boxes[i]) !=
             bg::covered_by(r.boost_boxes[i], r.boost_room);
      point +=
          hl::geometry::Contains(r.room, r.points[i]) != bg::covered_by(r.points[i], r.boost_room);
      BoostMultiPolygon out;
      bg::intersection(r.boost_room, r.boost_boxes[i], out);
      const double a = hl::geometry::IntersectionArea(r.room, r.boxes[i]), b = bg::area(out);
      area_bits += a != b;
      area_max = std::max(area_max, std::abs(a - b));
    }
  }
  state.counters["box_differ"] = box;
  state.counters["point_differ"] = point;
  state.counters["area_differ"] = area_bits;
  state.counters["area_max_diff"] = area_max;
}
BENCHMARK(BM_Disagreements)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
