// Design 3.9: the same seed gives the same layout bit for bit, whatever the thread count.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/base/random.h"
#include "core/layout/engine.h"
#include "tests/testing/fake_priors.h"
#include "tests/testing/layouts.h"
#include "tests/testing/scene_builders.h"

namespace hl::layout {
namespace {

using ::hl::testing::Door;
using ::hl::testing::FakePriors;
using ::hl::testing::HashLayout;
using ::hl::testing::MakeModel;
using ::hl::testing::MakeObject;
using ::hl::testing::RectRoom;

constexpr double kPi = geometry::kPi;

std::vector<uint64_t> LayOutAll(const std::vector<scene::Room>& rooms, const FakePriors& priors,
                                int threads, uint64_t job_seed) {
  std::vector<uint64_t> hashes(rooms.size());
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, rooms.size(), [&](size_t i) {
      LayoutOptions options;
      options.hyper = HyperMode::kFallback;
      options.min_coherence = 0;  // hand-made priors: one pose per spot
      auto out = LayoutRoom(rooms[i], priors, options, base::SeedFor(job_seed, rooms[i].id, 0));
      hashes[i] = out.ok() ? HashLayout(out->layout) : 0;
    });
  });
  return hashes;
}

TEST(DeterminismTest, SameSeedSameLayoutsWithOneAndTwoThreads) {
  FakePriors priors;
  priors.AddModel(MakeModel("bed", "bed", {1.6, 0.5, 2.0}, scene::Tier::kFloor, true));
  priors.AddModel(MakeModel("night", "nightstand", {0.45, 0.5, 0.4}));
  priors.AddModel(MakeModel("wardrobe", "wardrobe", {1.2, 2.0, 0.6}));
  priors.AddModel(MakeModel("desk", "desk", {1.2, 0.75, 0.6}, scene::Tier::kFloor, true));
  priors.AddModel(MakeModel("chair", "chair", {0.5, 0.9, 0.5}));
  priors.AddPairwise("bed", "night",
                     {{-1.1, 0, -0.75, 0}, {1.1, 0, -0.75, 0}, {1.12, 0, -0.78, 0.02}});
  priors.AddChains("bed", "night", {{0, 1}, {1, 0}, {2, 0}});
  priors.AddPairwise("desk", "chair", {{0, 0, 0.55, kPi}, {0.1, 0, 0.5, kPi}});
  priors.AddWall("bed", {{0, 0}, {0.05, 0.01}});
  std::vector<scene::Room> rooms;
  for (int r = 0; r < 40; ++r) {
    scene::Room room = RectRoom("room" + std::to_string(r), 3 + 0.1 * r, 3.5 + 0.05 * r);
    room.openings = {Door("d", 0.2, -0.05, 1.1, 0.05)};
    room.objects = {MakeObject("b", "bed"), MakeObject("n1", "night"), MakeObject("n2", "night"),
                    MakeObject("w", "wardrobe")};
    if (r % 2 == 0) {
      room.objects.push_back(MakeObject("d", "desk"));
      room.objects.push_back(MakeObject("c", "chair"));
    }
    rooms.push_back(std::move(room));
  }
  const auto one = LayOutAll(rooms, priors, 1, 42);
  const auto two = LayOutAll(rooms, priors, 2, 42);
  const auto again = LayOutAll(rooms, priors, 2, 42);
  const auto other = LayOutAll(rooms, priors, 2, 43);
  EXPECT_EQ(one, two);
  EXPECT_EQ(two, again);
  EXPECT_NE(one, other);
  for (uint64_t h : one) EXPECT_NE(h, 0u);
}

}  // namespace
}  // namespace hl::layout
