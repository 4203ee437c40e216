// Determinism pinned (design 3.9, in the manner of box2d's cross-platform determinism test): fixed
// rooms, priors learnt from a fixed corpus and a fixed seed give layouts whose exact bits hash to a
// pinned value. A change in arithmetic, iteration order or random draws anywhere between corpus
// generation and arranging changes the hash; the 1-vs-N-thread tests cannot see such a change.
//
// When a change is meant to alter layouts, run this test, check the new layouts' quality (eval,
// the acceptance tests) and pin the printed hash here in the same commit.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cstdio>
#include <memory>
#include <string>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/layout/in_process.h"
#include "core/priors/learn.h"
#include "store/prior_store.h"
#include "tests/pipeline/pipeline_test_helpers.h"

namespace hl::layout {
namespace {

// FNV-1a, 64 bit: defined by its constants, the same on every platform and standard library.
class Fnv1a {
 public:
  void Add(const std::string& bytes) {
    for (unsigned char c : bytes) {
      hash_ ^= c;
      hash_ *= 0x100000001b3ull;
    }
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

// Exact, portable text of a double: hexadecimal floating point ("%a").
std::string Hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

// Every field of a layout that reaches an output file, except timings.
std::string Canonical(const scene::RoomLayout& layout) {
  std::string out = layout.room_id + "\n";
  for (const scene::ObjectLayout& o : layout.objects) {
    out += o.object_id + " " + Hex(o.transform.x) + " " + Hex(o.transform.y) + " " +
           Hex(o.transform.z) + " " + Hex(o.transform.theta) + " " + (o.placed ? "1" : "0") + " " +
           std::to_string(o.group_id) + " " + o.parent_id + " " + Hex(o.local_bbox.min.x) + " " +
           Hex(o.local_bbox.max.z) + "\n";
  }
  const scene::LayoutStats& s = layout.stats;
  out += Hex(s.crowding) + " " + std::to_string(s.poses_tried) + " " + std::to_string(s.groups) +
         " " + std::to_string(s.groups_discarded) + " " + std::to_string(s.objects_discarded) +
         "\n";
  return out;
}

struct Golden {
  uint64_t hash = 0;
  int rooms = 0;
  int placed = 0;
  int hyper_used = 0;  // the priors were read: the set is not laid out without them
};

Golden LayOutGoldenSet() {
  const corpus::Corpus learn_corpus = corpus::GenerateCorpus({300, 101});
  const corpus::Corpus rooms = corpus::GenerateCorpus({60, 202});
  const priors::LearnedPriors learned =
      priors::LearnPriors(learn_corpus.rooms, learn_corpus.catalog, priors::LearnOptions{});
  std::unique_ptr<store::PriorStore> s = testing::StoreOfLearnedPriors(learn_corpus, learned);

  Golden golden;
  Fnv1a hash;
  LayoutOptions options;
  options.hyper = HyperMode::kWait;  // hyper-relations generated in process, seeded by their key
  for (const scene::Room& room : rooms.rooms) {
    absl::StatusOr<scene::RoomLayout> layout = LayoutRoomInProcess(
        room, *s, s.get(), options, priors::HyperOptions{}, base::SeedFor(2024, room.id, 0));
    EXPECT_TRUE(layout.ok()) << layout.status();
    if (!layout.ok()) continue;
    hash.Add(Canonical(*layout));
    ++golden.rooms;
    for (const scene::ObjectLayout& o : layout->objects) golden.placed += o.placed ? 1 : 0;
    golden.hyper_used += layout->stats.hyper_used;
  }
  golden.hash = hash.value();
  return golden;
}

// The pinned layouts of the golden set. Update deliberately, see the header comment.
constexpr uint64_t kGoldenHash = 0x3464a5854ff83af0ull;

TEST(GoldenLayoutTest, PinnedHashOfTheGoldenSet) {
  const Golden golden = LayOutGoldenSet();
  std::printf("golden set: %d rooms, %d objects placed, hash 0x%016" PRIx64 "\n", golden.rooms,
              golden.placed, golden.hash);
  ASSERT_EQ(golden.rooms, 60);
  EXPECT_GT(golden.placed, 0);
  EXPECT_GT(golden.hyper_used, 0);
  EXPECT_EQ(golden.hash, kGoldenHash)
      << "layouts of the golden set changed: if intended, pin the printed hash";
}

}  // namespace
}  // namespace hl::layout
