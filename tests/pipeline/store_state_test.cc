// Issue 9 item 7: layouts do not depend on the prior store's state. The same rooms, seed and prior
// version give the same layouts whether the hyper-relations they need were generated during the
// run, stored before it, generated while laying out other rooms in another order, or could not be
// stored at all (a store whose disk is full).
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
                             const std::vector<size_t>& order, const priors::PriorSource& source,
                             priors::PriorSink* sink) {
  std::vector<uint64_t> hashes(rooms.size(), 0);
  LayoutOptions options;
  options.hyper = HyperMode::kWait;
  for (size_t i : order) {
    absl::StatusOr<scene::RoomLayout> layout = LayoutRoomInProcess(
        rooms[i], source, sink, options, priors::HyperOptions{}, base::SeedFor(7, rooms[i].id, 0));
    EXPECT_TRUE(layout.ok()) << layout.status();
    if (layout.ok()) hashes[i] = HashLayout(*layout);
  }
  return hashes;
}
std::vector<uint64_t> LayOut(const std::vector<scene::Room>& rooms,
                             const std::vector<size_t>& order, store::PriorStore& s) {
  return LayOut(rooms, order, s, &s);
}

// A sink that takes nothing, as a store whose disk is full answers.
class FullSink final : public priors::PriorSink {
 public:
  absl::Status PutHyper(const priors::HyperRelation&) override {
    ++refused;
    return absl::UnavailableError("prior store 'x': 0 bytes free (disk full?)");
  }
  int refused = 0;
};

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

TEST(StoreStateTest, RelationsTheStoreCannotTakeAreUsedUnstoredWithTheSameLayouts) {
  const corpus::Corpus learn_corpus = corpus::GenerateCorpus({1000, 31});
  corpus::Corpus rooms = learn_corpus;
  rooms.rooms.resize(60);
  const priors::LearnedPriors learned =
      priors::LearnPriors(learn_corpus.rooms, learn_corpus.catalog, priors::LearnOptions{});
  std::vector<size_t> order(rooms.rooms.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::unique_ptr<store::PriorStore> stored = testing::StoreOfLearnedPriors(learn_corpus, learned);
  const std::vector<uint64_t> expected = LayOut(rooms.rooms, order, *stored);
  std::unique_ptr<store::PriorStore> full = testing::StoreOfLearnedPriors(learn_corpus, learned);
  FullSink sink;
  EXPECT_EQ(LayOut(rooms.rooms, order, *full, &sink), expected);
  EXPECT_GT(sink.refused, 0);  // the rooms needed relations, none of which was stored
  // A sink failing otherwise (the data damaged) fails the room.
  class DamagedSink final : public priors::PriorSink {
   public:
    absl::Status PutHyper(const priors::HyperRelation&) override {
      return absl::DataLossError("damaged");
    }
  } damaged;
  int failed = 0;
  for (const scene::Room& room : rooms.rooms) {
    failed += LayoutRoomInProcess(room, *full, &damaged, {.hyper = HyperMode::kWait},
                                  priors::HyperOptions{}, 7)
                  .status()
                  .code() == absl::StatusCode::kDataLoss;
  }
  EXPECT_GT(failed, 0);
}

}  // namespace
}  // namespace hl::layout
