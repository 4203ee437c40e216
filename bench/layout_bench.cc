// Layout engine latency (issue 4): per room by crowding bucket (median, p99) with priors cached,
// hyper-relation generation time, and the cost of a cold room (RocksDB freshly opened). Budgets
// (design 9): median under 0.5 ms for rooms of up to 20 objects, a cold room under 5 ms; (issue 9)
// over all rooms median <= 0.1 ms, p99 <= 1 ms, mean <= 2 x median, on the default corpus and on
// furnished rooms of the user's own ($HL_BENCH_ROOMS with $HL_BENCH_STORE).
//
// Priors are learnt from a 600-room corpus (seed 101); the rooms laid out come from a disjoint
// corpus (seed 202). The summary tables print first, then the Google Benchmark micro loops.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include "core/base/env.h"
#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/formats/sk_format.h"
#include "core/layout/crowding_stats.h"
#include "core/priors/learn.h"
#include "pipeline/batch.h"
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
  // The store's folder, removed by main at the end (the fixture itself lives until exit).
  void RemoveStore() const {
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

// Lays out `rooms` once to warm `cached` (and, with `sink`, to generate missing hyper-relations),
// then times kRepeats layouts per room on one core and prints the crowding table and the issue-9
// budgets: median <= 0.1 ms, p99 <= 1 ms, mean <= 2 x median over all rooms.
void PrintWarmLatency(const char* label, const std::vector<hl::scene::Room>& rooms,
                      const hl::priors::PriorSource& cached, hl::priors::PriorSink* sink) {
  hl::layout::LayoutOptions options;
  for (const auto& room : rooms) {
    if (sink != nullptr) (void)hl::layout::LayoutRoomInProcess(room, cached, sink, options, {}, 1);
    (void)hl::layout::LayoutRoom(room, cached, options, 1);
  }
  constexpr int kRepeats = 5;
  std::vector<hl::layout::RoomRecord> records;
  std::vector<double> all_ms, small_rooms_ms;
  int objects = 0, discarded = 0;
  for (int rep = 0; rep < kRepeats; ++rep) {
    for (const auto& room : rooms) {
      const auto start = Clock::now();
      auto out = hl::layout::LayoutRoom(room, cached, options, hl::base::SeedFor(rep, room.id, 0));
      const double ms = MsSince(start);
      if (!out.ok()) continue;
      hl::layout::RoomRecord r;
      r.room_id = room.id;
      r.ok = out->missing_hyper.empty();
      r.objects = static_cast<int>(room.objects.size());
      r.stats = out->layout.stats;
      r.stats.total_us = static_cast<int64_t>(ms * 1000);
      records.push_back(r);
      all_ms.push_back(ms);
      objects += r.objects;
      discarded += r.stats.objects_discarded;
      if (room.objects.size() <= 20) small_rooms_ms.push_back(ms);
    }
  }
  std::printf("\nwarm layout, %s (priors cached, one core), %zu rooms x %d seeds:\n", label,
              rooms.size(), kRepeats);
  std::printf("%-14s %6s %8s %9s %10s %10s %10s\n", "crowding", "rooms", "rooms_ok", "discarded",
              "median ms", "p99 ms", "max ms");
  for (const auto& b : hl::layout::BucketByCrowding(records)) {
    std::printf("[%.1f, %.1f)     %6d %8d %9d %10.3f %10.3f %10.3f\n", b.crowding_lo, b.crowding_hi,
                b.rooms, b.rooms_ok, b.objects_discarded, b.p50_ms, b.p99_ms, b.max_ms);
  }
  const double median = hl::layout::Percentile(all_ms, 0.5);
  const double p99 = hl::layout::Percentile(all_ms, 0.99);
  double mean = 0;
  for (double ms : all_ms) mean += ms;
  mean = all_ms.empty() ? 0 : mean / static_cast<double>(all_ms.size());
  auto verdict = [](bool ok) { return ok ? "PASS" : "FAIL"; };
  std::printf(
      "all rooms: median %.3f ms (budget 0.1: %s), p99 %.3f ms (budget 1: %s), mean %.3f ms = "
      "%.2f x median (budget 2: %s); objects discarded %d of %d (%.2f %%)\n",
      median, verdict(median <= 0.1), p99, verdict(p99 <= 1.0), mean,
      median > 0 ? mean / median : 0, verdict(mean <= 2 * median), discarded, objects,
      objects > 0 ? 100.0 * discarded / objects : 0);
  if (!small_rooms_ms.empty()) {
    const double small = hl::layout::Percentile(small_rooms_ms, 0.5);
    std::printf(
        "rooms of <= 20 objects: median %.3f ms, p99 %.3f ms; budget 0.5 ms -> %.2fx of budget\n",
        small, hl::layout::Percentile(small_rooms_ms, 0.99), small / 0.5);
  }
}

// Furnished rooms of the user's own: SK-format files in $HL_BENCH_ROOMS laid out with the RocksDB
// prior store in $HL_BENCH_STORE (bench/real_frames.sh prepares both from the reference data).
// Missing hyper-relations are generated into the store during the warm-up.
void PrintUserRooms() {
  const char* rooms_dir = std::getenv("HL_BENCH_ROOMS");
  const char* store_dir = std::getenv("HL_BENCH_STORE");
  if (rooms_dir == nullptr || store_dir == nullptr) {
    std::printf(
        "\n(set HL_BENCH_ROOMS and HL_BENCH_STORE to time furnished rooms of your own: "
        "bench/real_frames.sh)\n");
    return;
  }
  absl::StatusOr<std::vector<std::string>> files =
      hl::base::ListJsonInputs(*hl::base::Env::Default(), rooms_dir);
  if (!files.ok()) {
    std::fprintf(stderr, "HL_BENCH_ROOMS: %s\n", files.status().ToString().c_str());
    std::exit(1);
  }
  std::vector<hl::scene::Room> rooms;
  for (const std::string& path : *files) {
    absl::StatusOr<hl::formats::SkScene> scene = hl::formats::ReadSkFile(path);
    if (!scene.ok()) {
      std::fprintf(stderr, "%s\n", scene.status().ToString().c_str());
      continue;
    }
    for (auto& room : scene->rooms) {
      if (room.ok()) rooms.push_back(std::move(room->room));
    }
  }
  auto rocks = hl::store::OpenRocksDbStore(store_dir);
  if (!rocks.ok()) {
    std::fprintf(stderr, "HL_BENCH_STORE: %s\n", rocks.status().ToString().c_str());
    std::exit(1);
  }
  hl::store::CachingPriorSource cached(rocks->get());
  const std::string label = std::string("rooms of ") + rooms_dir;
  PrintWarmLatency(label.c_str(), rooms, cached, rocks->get());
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
  PrintWarmLatency("default corpus", f.rooms.rooms, *f.cached, nullptr);
  PrintUserRooms();
  PrintColdRooms(f);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  f.RemoveStore();
  return 0;
}
