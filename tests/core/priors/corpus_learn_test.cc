// Learning on the default synthetic corpus: sane figures and bit-identical output for 1 and N
// threads (compared through a hash of every learnt number).
#include <cstring>
#include <string>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "gtest/gtest.h"
#include "tbb/global_control.h"

namespace hl::priors {
namespace {

void Append(std::string& bytes, double v) {
  char raw[sizeof(double)];
  std::memcpy(raw, &v, sizeof(double));
  bytes.append(raw, sizeof(double));
}

uint64_t HashLearned(const LearnedPriors& learned) {
  std::string bytes;
  for (const PairwisePriors& p : learned.pairwise) {
    bytes += p.dominant + "|" + p.secondary + ";";
    for (const RelativePose& pose : p.poses) {
      for (double v : {pose.x, pose.y, pose.z, pose.theta}) Append(bytes, v);
    }
    Append(bytes, p.samples_removed);
  }
  for (const PatternChains& c : learned.chains) {
    for (const auto& chain : c.chains) {
      for (uint32_t i : chain) Append(bytes, i);
      bytes += ";";
    }
  }
  for (const WallPriors& w : learned.wall) {
    bytes += w.model;
    for (const WallSample& s : w.samples) {
      Append(bytes, s.distance);
      Append(bytes, s.orientation);
    }
  }
  return base::HashString(bytes);
}

TEST(CorpusLearnTest, DefaultCorpusLearnsDeterministicallyWithAnyThreadCount) {
  const corpus::Corpus corpus = corpus::GenerateCorpus(corpus::CorpusOptions{400, 3});
  const LearnedPriors many = LearnPriors(corpus.rooms, corpus.catalog, LearnOptions{});
  LearnedPriors one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = LearnPriors(corpus.rooms, corpus.catalog, LearnOptions{});
  }
  EXPECT_EQ(HashLearned(many), HashLearned(one));

  const LearnReport& r = many.report;
  EXPECT_EQ(r.rooms, 400u);
  EXPECT_EQ(r.rooms_invalid, 0u) << (r.room_errors.empty() ? "" : r.room_errors[0]);
  EXPECT_EQ(r.objects_unknown_model, 0u);
  EXPECT_GT(r.pairs, 10u);
  EXPECT_EQ(r.samples, r.samples_kept + r.samples_removed);
  EXPECT_GT(r.samples_removed, 0u);             // the corpus carries outliers
  EXPECT_LT(r.samples_removed, r.samples / 5);  // and mostly good samples
  EXPECT_EQ(r.chains, r.samples_kept);          // one chain per kept prior
  EXPECT_GT(r.wall_priors, 5u);
  // A different seed changes only randomised parts, never the extracted samples' count.
  LearnOptions other;
  other.seed = 17;
  EXPECT_EQ(LearnPriors(corpus.rooms, corpus.catalog, other).report.samples, r.samples);
}

}  // namespace
}  // namespace hl::priors
