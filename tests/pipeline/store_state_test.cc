// Issue 9 item 7: layouts do not depend on the prior store's state. The same rooms, seed and prior
// version give the same layouts whether the hyper-relations they need were generated during the
// run, stored before it, or generated while laying out other rooms in another order.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/layout/in_process.h"
#include "core/priors/learn.h"
#include "store/prior_store.h"
#include "tests/pipeline/pipeline_test_helpers.h"
#include "tests/testing/layouts.h"

namespace hl::layout {
namespace {

using ::hl::testing::HashLayout;
// Hashes of the layouts of `rooms` taken in `order`, reported in room order.
std::vector<uint64_t> LayOut(const std::vector<scene::Room>& rooms,
                             const std::vector<size_t>& order, store::PriorStore& s) {
  std::vector<uint64_t> hashes(rooms.size(), 0);
  LayoutOptions options;
  options.hyper = HyperMode::kWait;
  for (size_t i : order) {
    absl::StatusOr<scene::RoomLayout> layout = LayoutRoomInProcess(
        rooms[i], s, &s, options, priors::HyperOptions{}, base::SeedFor(7, rooms[i].id, 0));
    EXPECT_TRUE(layout.ok()) << layout.status();
    if (layout.ok()) hashes[i] = HashLayout(*layout);
  }
  return hashes;
}

TEST(StoreStateTest, FreshWarmedAndOtherwiseWarmedStoresGiveTheSameLayouts) {
  const corpus::Corpus learn_corpus = corpus::GenerateCorpus({200, 31});
  const corpus::Corpus rooms = corpus::GenerateCorpus({40, 32});
  const priors::LearnedPriors learned =
      priors::LearnPriors(learn_corpus.rooms, learn_corpus.catalog, priors::LearnOptions{});
  std::vector<size_t> forward(rooms.rooms.size()), backward(rooms.rooms.size());
  for (size_t i = 0; i < forward.size(); ++i) {
    forward[i] = i;
    backward[i] = forward.size() - 1 - i;
  }
  std::unique_ptr<store::PriorStore> fresh = testing::StoreOfLearnedPriors(learn_corpus, learned);
  const std::vector<uint64_t> generated = LayOut(rooms.rooms, forward, *fresh);
  const std::vector<uint64_t> warmed = LayOut(rooms.rooms, forward, *fresh);
  std::unique_ptr<store::PriorStore> other = testing::StoreOfLearnedPriors(learn_corpus, learned);
  const std::vector<uint64_t> other_order = LayOut(rooms.rooms, backward, *other);
  EXPECT_EQ(generated, warmed);
  EXPECT_EQ(generated, other_order);
}

}  // namespace
}  // namespace hl::layout
