// Benchmarks of prior learning (design 9: learning from a 10,000-room corpus under 60 s): DPC at
// K = 1,000 / 4,000 / 16,000 samples, the whole pipeline on the default corpus, and hyper-relation
// generation for a 3-5 member key.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "benchmark/benchmark.h"
#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/geometry/geometry.h"
#include "core/priors/dpc.h"
#include "core/priors/hyper_relation.h"
#include "core/priors/learn.h"

namespace hl::priors {
namespace {

double Normal(base::Rng& rng) {
  const double u1 = 1.0 - rng.Uniform();
  const double u2 = rng.Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * geometry::kPi * u2);
}

// K samples: six chair-like seats (sigma 3 cm, 0.05 rad) plus 5 % uniform outliers.
std::vector<RelativePose> SeatSamples(size_t k, uint64_t seed) {
  base::Rng rng(seed);
  const RelativePose seats[6] = {{-0.4, 0, 0.75, 3.1}, {0.4, 0, 0.75, 3.1}, {-0.4, 0, -0.75, 0},
                                 {0.4, 0, -0.75, 0},   {1.1, 0, 0, -1.57},  {-1.1, 0, 0, 1.57}};
  std::vector<RelativePose> out;
  out.reserve(k);
  for (size_t i = 0; i < k; ++i) {
    if (i % 20 == 19) {
      out.push_back(
          {rng.Uniform(-3, 3), 0, rng.Uniform(-3, 3), rng.Uniform(-geometry::kPi, geometry::kPi)});
      continue;
    }
    const RelativePose& s = seats[rng.Below(6)];
    out.push_back({s.x + 0.03 * Normal(rng), 0, s.z + 0.03 * Normal(rng),
                   geometry::WrapAngle(s.theta + 0.05 * Normal(rng))});
  }
  return out;
}

void BM_Dpc(benchmark::State& state) {
  const std::vector<RelativePose> samples = SeatSamples(static_cast<size_t>(state.range(0)), 1);
  DpcResult result;
  for (auto _ : state) {
    result = RunDpc(samples, DpcOptions{});
    benchmark::DoNotOptimize(result.kept);
  }
  state.counters["K"] = static_cast<double>(samples.size());
  state.counters["exact"] = result.exact ? 1 : 0;
  state.counters["d_c_mm"] = result.d_c * 1000;
  state.counters["kept"] = static_cast<double>(result.kept);
  state.counters["removed"] = static_cast<double>(result.removed);
}
BENCHMARK(BM_Dpc)->Arg(1000)->Arg(4000)->Arg(16000)->Unit(benchmark::kMillisecond);

// The 10,000-room default corpus, generated once.
const corpus::Corpus& DefaultCorpus() {
  static const corpus::Corpus* const kCorpus = [] {
    const absl::Time start = absl::Now();
    auto* c = new corpus::Corpus(corpus::GenerateCorpus(corpus::CorpusOptions{10000, 1}));
    std::printf("generated %zu corpus rooms in %.2f s\n", c->rooms.size(),
                absl::ToDoubleSeconds(absl::Now() - start));
    return c;
  }();
  return *kCorpus;
}

const LearnedPriors& DefaultLearned() {
  static const LearnedPriors* const kLearned = [] {
    const corpus::Corpus& c = DefaultCorpus();
    return new LearnedPriors(LearnPriors(c.rooms, c.catalog, LearnOptions{}));
  }();
  return *kLearned;
}

void BM_LearnDefaultCorpus(benchmark::State& state) {
  const corpus::Corpus& c = DefaultCorpus();
  LearnReport report;
  size_t largest = 0;
  double sum_k2 = 0;
  for (auto _ : state) {
    LearnedPriors learned = LearnPriors(c.rooms, c.catalog, LearnOptions{});
    report = learned.report;
    for (const PairwisePriors& p : learned.pairwise) {
      const size_t k = p.poses.size() + p.samples_removed;
      largest = std::max(largest, k);
      sum_k2 += static_cast<double>(k) * static_cast<double>(k);
    }
    benchmark::DoNotOptimize(learned.pairwise.data());
  }
  state.counters["largest_pair_K"] = static_cast<double>(largest);
  state.counters["sum_K2"] = sum_k2;
  state.counters["rooms"] = static_cast<double>(report.rooms);
  state.counters["rooms_per_s"] = static_cast<double>(report.rooms) / report.total_s;
  state.counters["budget_60s_ratio"] = report.total_s / 60.0;
  state.counters["pairs"] = static_cast<double>(report.pairs);
  state.counters["samples"] = static_cast<double>(report.samples);
  state.counters["kept"] = static_cast<double>(report.samples_kept);
  state.counters["removed"] = static_cast<double>(report.samples_removed);
  state.counters["chains"] = static_cast<double>(report.chains);
  state.counters["wall_priors"] = static_cast<double>(report.wall_priors);
  std::printf(
      "learn: %zu rooms (%zu invalid), %zu objects (%zu unknown model), %zu object pairs, "
      "%zu model pairs seen, %zu below support, %zu all noise -> %zu pairwise priors; "
      "samples %zu kept %zu removed %zu (%.2f %%); chains %zu; wall priors %zu (%zu samples)\n"
      "phases [s]: validate %.3f extract %.3f denoise %.3f chains %.3f wall %.3f total %.3f\n",
      report.rooms, report.rooms_invalid, report.objects, report.objects_unknown_model,
      report.object_pairs, report.model_pairs_seen, report.model_pairs_below_support,
      report.model_pairs_all_noise, report.pairs, report.samples, report.samples_kept,
      report.samples_removed,
      report.samples ? 100.0 * report.samples_removed / report.samples : 0.0, report.chains,
      report.wall_priors, report.wall_samples, report.validate_s, report.extract_s,
      report.denoise_s, report.chains_s, report.wall_s, report.total_s);
}
BENCHMARK(BM_LearnDefaultCorpus)->Iterations(1)->Unit(benchmark::kSecond);

// A key of `members` secondaries around the dominant with the most distinct non-dominant
// secondaries: its best-supported ones, floor tier first (those collide).
HyperKey BusiestKey(const LearnedPriors& learned, const scene::ModelCatalog& catalog,
                    size_t members) {
  // Secondaries that may lead a group themselves (a bed near a dressing table) are left out: the
  // key should look like a real group.
  std::map<std::string, std::vector<const PairwisePriors*>> by_dominant;
  for (const PairwisePriors& p : learned.pairwise) {
    if (!catalog.Find(p.secondary)->dominant) by_dominant[p.dominant].push_back(&p);
  }
  const std::vector<const PairwisePriors*>* best = nullptr;
  std::string dominant;
  for (const auto& [d, list] : by_dominant) {
    if (best == nullptr || list.size() > best->size()) {
      best = &list;
      dominant = d;
    }
  }
  std::vector<const PairwisePriors*> ranked = *best;
  std::sort(ranked.begin(), ranked.end(), [&](const PairwisePriors* a, const PairwisePriors* b) {
    const bool fa = catalog.Find(a->secondary)->tier == scene::Tier::kFloor;
    const bool fb = catalog.Find(b->secondary)->tier == scene::Tier::kFloor;
    if (fa != fb) return fa;
    return a->poses.size() > b->poses.size();
  });
  std::vector<std::string> secondaries;
  for (size_t i = 0; i < std::min(members, ranked.size()); ++i) {
    secondaries.push_back(ranked[i]->secondary);
  }
  return HyperKey::Make(dominant, std::move(secondaries));
}

void BM_GenerateHyperRelation(benchmark::State& state) {
  const LearnedPriors& learned = DefaultLearned();
  const scene::ModelCatalog& catalog = DefaultCorpus().catalog;
  const HyperKey key = BusiestKey(learned, catalog, static_cast<size_t>(state.range(0)));
  size_t candidates = 0;
  for (const std::string& s : key.secondaries) {
    for (const PairwisePriors& p : learned.pairwise) {
      if (p.dominant == key.dominant && p.secondary == s) candidates += p.poses.size();
    }
  }
  size_t found = 0;
  uint64_t seed = 1;
  for (auto _ : state) {
    absl::StatusOr<HyperRelation> r =
        GenerateHyperRelation(key, learned.pairwise, catalog, 1, HyperOptions{}, seed++);
    if (!r.ok()) {
      state.SkipWithError(std::string(r.status().message()).c_str());
      break;
    }
    found = r->priors.size();
  }
  state.SetLabel(key.Encode());
  state.counters["members"] = static_cast<double>(key.secondaries.size());
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["hyper_priors"] = static_cast<double>(found);
}
BENCHMARK(BM_GenerateHyperRelation)->Arg(3)->Arg(4)->Arg(5)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hl::priors

BENCHMARK_MAIN();
