// Layout engine latency (issue 4): per room by crowding bucket (median, p99) with priors cached,
// hyper-relation generation time, and the cost of a cold room (RocksDB freshly opened). Budget
// (design 9): median under 0.5 ms for rooms of up to 20 objects, a cold room under 5 ms.
//
// Priors are learnt from a 600-room corpus (seed 101); the rooms laid out come from a disjoint
// corpus (seed 202). The summary tables print first, then the Google Benchmark micro loops.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/layout/batch.h"
#include "core/layout/crowding_stats.h"
#include "core/priors/learn.h"
#include "store/caching_prior_source.h"
#include "store/prior_store.h"
#include "store/rocksdb_store.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

hl::store::WriteBatch LearnedBatch(const hl::corpus::Corpus& c) {
  const hl::priors::LearnedPriors learned = hl::priors::LearnPriors(c.rooms, c.catalog, {});
  hl::store::WriteBatch batch;
  batch.version = 1;
  for (const std::string& id : c.catalog.SortedIds()) batch.models.push_back(*c.catalog.Find(id));
  batch.pairwise = learned.pairwise;
  batch.chains = learned.chains;
  batch.walls = learned.wall;
  return batch;
}

struct Fixture {
  hl::corpus::Corpus rooms;
  std::unique_ptr<hl::store::PriorStore> store;
  std::unique_ptr<hl::store::CachingPriorSource> cached;
  fs::path rocks_dir;
  std::vector<hl::priors::HyperKey> hyper_keys;

  Fixture() {
    const hl::corpus::Corpus learn = hl::corpus::GenerateCorpus({.rooms = 600, .seed = 101});
    rooms = hl::corpus::GenerateCorpus({.rooms = 500, .seed = 202});
    const hl::store::WriteBatch batch = LearnedBatch(learn);
    store = hl::store::NewMemoryStore();
    if (!store->Write(batch).ok() || !store->PutMeta({1, "bench", ""}).ok()) std::abort();
    // Collect the hyper keys the rooms need, then generate them (timed separately below).
    hl::layout::LayoutOptions options;
    for (const auto& room : rooms.rooms) {
      auto out = hl::layout::LayoutRoom(room, *store, options, hl::base::SeedFor(1, room.id, 0));
      if (!out.ok()) continue;
      for (auto& k : out->missing_hyper) {
        if (std::find(hyper_keys.begin(), hyper_keys.end(), k) == hyper_keys.end())
          hyper_keys.push_back(k);
      }
    }
    cached = std::make_unique<hl::store::CachingPriorSource>(store.get());
    rocks_dir = fs::temp_directory_path() / ("hl_layout_bench_" + std::to_string(::getpid()));
    auto rocks = hl::store::OpenRocksDbStore(rocks_dir.string());
    if (!rocks.ok() || !(*rocks)->Write(batch).ok() || !(*rocks)->PutMeta({1, "bench", ""}).ok())
      std::abort();
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(rocks_dir, ec);
  }
};

Fixture& GetFixture() {
  static Fixture* f = new Fixture();
  return *f;
}

void PrintHyperGeneration(Fixture& f) {
  std::vector<double> ms;
  for (const auto& key : f.hyper_keys) {
    const auto start = Clock::now();
    auto relation =
        hl::priors::GenerateHyperRelation(key, *f.store, {}, hl::layout::HyperSeed(key, 1));
    ms.push_back(MsSince(start));
    if (!relation.ok() || !f.store->PutHyper(*relation).ok()) std::abort();
  }
  std::printf(
      "hyper-relation generation (64 attempts): %zu keys, median %.3f ms, p99 %.3f ms, max %.3f "
      "ms\n",
      ms.size(), hl::layout::Percentile(ms, 0.5), hl::layout::Percentile(ms, 0.99),
      hl::layout::Percentile(ms, 1.0));
}

void PrintWarmLatency(Fixture& f) {
  // Warm the cache once, then time several layouts per room on one core.
  hl::layout::LayoutOptions options;
  for (const auto& room : f.rooms.rooms) (void)hl::layout::LayoutRoom(room, *f.cached, options, 1);
  constexpr int kRepeats = 5;
  std::vector<hl::layout::RoomRecord> records;
  std::vector<double> small_rooms_ms;
  for (int rep = 0; rep < kRepeats; ++rep) {
    for (const auto& room : f.rooms.rooms) {
      const auto start = Clock::now();
      auto out =
          hl::layout::LayoutRoom(room, *f.cached, options, hl::base::SeedFor(rep, room.id, 0));
      const double ms = MsSince(start);
      if (!out.ok()) continue;
      hl::layout::RoomRecord r;
      r.room_id = room.id;
      r.ok = out->missing_hyper.empty();
      r.objects = static_cast<int>(room.objects.size());
      r.stats = out->layout.stats;
      r.stats.total_us = static_cast<int64_t>(ms * 1000);
      records.push_back(r);
      if (room.objects.size() <= 20) small_rooms_ms.push_back(ms);
    }
  }
  std::printf("\nwarm layout (priors cached, one core), %zu rooms x %d seeds:\n",
              f.rooms.rooms.size(), kRepeats);
  std::printf("%-14s %6s %8s %9s %10s %10s %10s\n", "crowding", "rooms", "rooms_ok", "discarded",
              "median ms", "p99 ms", "max ms");
  for (const auto& b : hl::layout::BucketByCrowding(records)) {
    std::printf("[%.1f, %.1f)     %6d %8d %9d %10.3f %10.3f %10.3f\n", b.crowding_lo, b.crowding_hi,
                b.rooms, b.rooms_ok, b.objects_discarded, b.p50_ms, b.p99_ms, b.max_ms);
  }
  const double median = hl::layout::Percentile(small_rooms_ms, 0.5);
  std::printf(
      "rooms of <= 20 objects: median %.3f ms, p99 %.3f ms; budget 0.5 ms -> %.2fx of budget\n",
      median, hl::layout::Percentile(small_rooms_ms, 0.99), median / 0.5);
}

void PrintColdRooms(Fixture& f) {
  // A cold room: open the RocksDB store fresh (empty caches) and lay out one room through a new
  // CachingPriorSource, as a worker's first room does.
  std::vector<double> open_ms, layout_ms;
  hl::layout::LayoutOptions options;
  options.hyper = hl::layout::HyperMode::kFallback;
  for (size_t i = 0; i < 40; ++i) {
    const auto& room = f.rooms.rooms[(i * 37) % f.rooms.rooms.size()];
    hl::store::RocksDbStoreOptions ro;
    ro.read_only = true;
    const auto start = Clock::now();
    auto rocks = hl::store::OpenRocksDbStore(f.rocks_dir.string(), ro);
    if (!rocks.ok()) std::abort();
    open_ms.push_back(MsSince(start));
    hl::store::CachingPriorSource cache(rocks->get());
    const auto laid = Clock::now();
    if (!hl::layout::LayoutRoom(room, cache, options, 7).ok()) std::abort();
    layout_ms.push_back(MsSince(laid));
  }
  const double cold = hl::layout::Percentile(layout_ms, 0.5);
  std::printf(
      "\ncold room (RocksDB freshly opened, 40 rooms): open median %.3f ms; first layout median "
      "%.3f ms, "
      "p99 %.3f ms; budget 5 ms -> %.2fx of budget\n\n",
      hl::layout::Percentile(open_ms, 0.5), cold, hl::layout::Percentile(layout_ms, 0.99),
      cold / 5.0);
}

void BM_LayoutRoomWarm(benchmark::State& state) {
  Fixture& f = GetFixture();
  hl::layout::LayoutOptions options;
  size_t i = 0;
  int64_t objects = 0;
  for (auto _ : state) {
    const auto& room = f.rooms.rooms[i++ % f.rooms.rooms.size()];
    auto out = hl::layout::LayoutRoom(room, *f.cached, options, i);
    benchmark::DoNotOptimize(out);
    objects += static_cast<int64_t>(room.objects.size());
  }
  state.counters["rooms/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["objects/room"] =
      static_cast<double>(objects) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_LayoutRoomWarm)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  Fixture& f = GetFixture();
  PrintHyperGeneration(f);
  PrintWarmLatency(f);
  PrintColdRooms(f);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
