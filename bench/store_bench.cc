// Prior store benchmarks (design 4 and 9): RocksDB point lookups (warm), fetching everything a
// 20-object room needs from a freshly opened RocksDB store (budget: under 5 ms), the worker cache's
// hit path, and the same room over the store's gRPC service.
//
// The store is learnt once from a 2,000-room default corpus into a temporary folder. "Cold" means
// a DB reopened for every iteration: empty block cache, tables opened by DB::Open; the OS page
// cache stays warm (dropping it needs root).
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/formats/catalog_json.h"
#include "core/formats/reference_priors.h"
#include "core/priors/learn.h"
#include "store/caching_prior_source.h"
#include "store/publish.h"
#include "store/reference_import.h"
#include "store/rocksdb_store.h"
#include "store/room_priors.h"
#include "store/store_service.h"

namespace hl::store {
namespace {

using Clock = std::chrono::steady_clock;

struct Fixture {
  std::string dir;
  std::vector<std::pair<std::string, std::string>> pairs;  // every pairwise key
  std::vector<std::string> room;                           // model ids of a 20-object room
};

// Picks 20 objects' models the way real rooms combine them: whole corpus rooms, largest first,
// until 20 objects.
std::vector<std::string> TwentyObjectRoom(const corpus::Corpus& corpus) {
  std::vector<const scene::Room*> rooms;
  for (const auto& r : corpus.rooms) rooms.push_back(&r);
  std::stable_sort(rooms.begin(), rooms.end(), [](const auto* a, const auto* b) {
    return a->objects.size() > b->objects.size();
  });
  std::vector<std::string> ids;
  for (const auto* r : rooms) {
    for (const auto& o : r->objects) {
      if (ids.size() < 20) ids.push_back(o.model_id);
    }
    if (ids.size() >= 20) break;
  }
  return ids;
}

const Fixture& GetFixture() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    f->dir =
        (std::filesystem::temp_directory_path() / ("hl_store_bench_" + std::to_string(::getpid())))
            .string();
    std::filesystem::remove_all(f->dir);
    corpus::CorpusOptions options;
    options.rooms = 2000;
    const corpus::Corpus corpus = corpus::GenerateCorpus(options);
    const priors::LearnedPriors learned = priors::LearnPriors(corpus.rooms, corpus.catalog, {});
    for (const auto& p : learned.pairwise) f->pairs.emplace_back(p.dominant, p.secondary);
    f->room = TwentyObjectRoom(corpus);
    auto store = OpenRocksDbStore(f->dir);
    if (!store.ok() || !PublishLearnedPriors(**store, learned, corpus.catalog).ok()) {
      std::fprintf(stderr, "store_bench: cannot build the store in %s\n", f->dir.c_str());
      std::abort();
    }
    std::atexit([] { std::filesystem::remove_all(GetFixture().dir); });
    return f;
  }();
  return *fixture;
}

std::unique_ptr<PriorStore> OpenReadOnly(const std::string& dir) {
  RocksDbStoreOptions options;
  options.read_only = true;
  auto store = OpenRocksDbStore(dir, options);
  if (!store.ok()) {
    std::fprintf(stderr, "store_bench: %s\n", std::string(store.status().message()).c_str());
    std::abort();
  }
  return std::move(store).value();
}

// Sets p50/p99/max counters (in `unit_name`) from per-operation durations in seconds.
void Percentiles(benchmark::State& state, std::vector<double> seconds, double scale,
                 const std::string& unit) {
  if (seconds.empty()) return;
  std::sort(seconds.begin(), seconds.end());
  auto at = [&](double q) {
    return seconds[std::min(seconds.size() - 1, static_cast<size_t>(q * seconds.size()))];
  };
  state.counters["p50_" + unit] = at(0.50) * scale;
  state.counters["p99_" + unit] = at(0.99) * scale;
  state.counters["max_" + unit] = seconds.back() * scale;
}

void BM_RocksDbPointLookupWarm(benchmark::State& state) {
  const Fixture& f = GetFixture();
  auto store = OpenReadOnly(f.dir);
  for (const auto& [d, s] : f.pairs) benchmark::DoNotOptimize(store->GetPairwise(d, s));  // warm
  base::Rng rng(7);
  std::vector<double> latencies;
  latencies.reserve(1 << 16);
  for (auto _ : state) {
    const auto& [d, s] = f.pairs[rng.Below(f.pairs.size())];
    const auto t0 = Clock::now();
    auto p = store->GetPairwise(d, s);
    benchmark::DoNotOptimize(p);
    latencies.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  Percentiles(state, std::move(latencies), 1e6, "us");
  state.counters["pairs"] = static_cast<double>(f.pairs.size());
}
BENCHMARK(BM_RocksDbPointLookupWarm);

void BM_ColdRoomFetch20Objects(benchmark::State& state) {
  const Fixture& f = GetFixture();
  std::vector<double> fetch, open;
  size_t pairs = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto store = OpenReadOnly(f.dir);
    const auto t1 = Clock::now();
    auto bundle = FetchRoomPriors(*store, f.room);
    const auto t2 = Clock::now();
    if (!bundle.ok()) {
      state.SkipWithError("fetch failed");
      break;
    }
    pairs = bundle->pairwise.size();
    open.push_back(std::chrono::duration<double>(t1 - t0).count());
    fetch.push_back(std::chrono::duration<double>(t2 - t1).count());
    state.SetIterationTime(fetch.back());
  }
  std::sort(open.begin(), open.end());
  if (!open.empty()) state.counters["open_p50_ms"] = open[open.size() / 2] * 1e3;
  Percentiles(state, fetch, 1e3, "ms");
  state.counters["budget_ms"] = 5;
  state.counters["pairs_fetched"] = static_cast<double>(pairs);
  state.counters["objects"] = static_cast<double>(f.room.size());
}
BENCHMARK(BM_ColdRoomFetch20Objects)
    ->UseManualTime()
    ->Iterations(30)
    ->Unit(benchmark::kMillisecond);

// Priors in the reference system's format (pos-orient-3; the repository's fixture has three
// dominants with up to 1,200 poses per pair), imported as they are; the room holds the dominants
// and their distinct secondaries, at most 20 models.
struct ReferenceFixture {
  std::string dir;
  std::vector<std::string> room;
  size_t poses = 0;
};

const ReferenceFixture& GetReferenceFixture() {
  static const ReferenceFixture* fixture = [] {
    auto* f = new ReferenceFixture;
    f->dir = (std::filesystem::temp_directory_path() /
              ("hl_store_bench_ref_" + std::to_string(::getpid())))
                 .string();
    std::filesystem::remove_all(f->dir);
    // $HL_REFERENCE_DIR when set (real data of the same layout), else the repository's own
    // tests/data/reference.
    const char* env = std::getenv("HL_REFERENCE_DIR");
    const bool from_env = env != nullptr && *env != '\0';
    const std::string reference = from_env ? env : HL_DEFAULT_REFERENCE_DIR;
    std::fprintf(stderr, "store_bench: reference priors from %s%s\n", reference.c_str(),
                 from_env ? " (HL_REFERENCE_DIR)" : "");
    auto catalog = formats::ReadModelCatalog(reference + "/models.json");
    auto read = formats::ReadReferencePriors(reference + "/priors/pos-orient-3");
    auto store = OpenRocksDbStore(f->dir);
    if (!catalog.ok() || !read.ok() || !store.ok()) {
      std::fprintf(stderr, "store_bench: cannot read the reference priors under %s\n",
                   reference.c_str());
      std::abort();
    }
    ImportInput input;
    input.pairwise = read->pairwise;
    std::vector<std::string> ids;
    for (const auto& p : read->pairwise) {
      ids.push_back(p.dominant);
      ids.push_back(p.secondary);
      f->poses += p.poses.size();
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    ids.resize(std::min<size_t>(ids.size(), 20));
    f->room = ids;
    if (!ImportPriors(**store, catalog->catalog, input, {}).ok()) std::abort();
    std::atexit([] { std::filesystem::remove_all(GetReferenceFixture().dir); });
    return f;
  }();
  return *fixture;
}

void BM_ColdRoomFetchReferencePriors(benchmark::State& state) {
  const ReferenceFixture& f = GetReferenceFixture();
  std::vector<double> fetch;
  size_t poses = 0;
  for (auto _ : state) {
    auto store = OpenReadOnly(f.dir);
    const auto t0 = Clock::now();
    auto bundle = FetchRoomPriors(*store, f.room);
    fetch.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    if (!bundle.ok()) {
      state.SkipWithError("fetch failed");
      break;
    }
    poses = 0;
    for (const auto& p : bundle->pairwise) poses += p->poses.size();
    state.SetIterationTime(fetch.back());
  }
  Percentiles(state, fetch, 1e3, "ms");
  state.counters["budget_ms"] = 5;
  state.counters["objects"] = static_cast<double>(f.room.size());
  state.counters["poses_fetched"] = static_cast<double>(poses);
}
BENCHMARK(BM_ColdRoomFetchReferencePriors)
    ->UseManualTime()
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

void BM_WarmRoomFetch20Objects(benchmark::State& state) {
  const Fixture& f = GetFixture();
  auto store = OpenReadOnly(f.dir);
  benchmark::DoNotOptimize(FetchRoomPriors(*store, f.room));
  for (auto _ : state) benchmark::DoNotOptimize(FetchRoomPriors(*store, f.room));
}
BENCHMARK(BM_WarmRoomFetch20Objects)->Unit(benchmark::kMicrosecond);

void BM_CacheHit(benchmark::State& state) {
  const Fixture& f = GetFixture();
  auto store = OpenReadOnly(f.dir);
  CachingPriorSource cache(store.get());
  for (const auto& [d, s] : f.pairs) benchmark::DoNotOptimize(cache.GetPairwise(d, s));
  base::Rng rng(7);
  std::vector<double> latencies;
  latencies.reserve(1 << 16);
  for (auto _ : state) {
    const auto& [d, s] = f.pairs[rng.Below(f.pairs.size())];
    const auto t0 = Clock::now();
    auto p = cache.GetPairwise(d, s);
    benchmark::DoNotOptimize(p);
    latencies.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  Percentiles(state, std::move(latencies), 1e9, "ns");
  const auto c = cache.counters();
  state.counters["hit_rate"] =
      c.hits + c.misses > 0 ? static_cast<double>(c.hits) / (c.hits + c.misses) : 0;
  state.counters["cache_MB"] = c.bytes / 1e6;
}
BENCHMARK(BM_CacheHit);

void BM_RemoteRoomFetch20Objects(benchmark::State& state) {
  const Fixture& f = GetFixture();
  auto store = OpenReadOnly(f.dir);
  StoreServiceImpl service(store.get());
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  auto server = builder.BuildAndStart();
  auto remote = RemotePriorSource::Connect(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  if (!remote.ok()) {
    state.SkipWithError("connect failed");
    return;
  }
  std::vector<double> latencies;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto bundle = (*remote)->GetRoomPriors(f.room);
    benchmark::DoNotOptimize(bundle);
    latencies.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  Percentiles(state, std::move(latencies), 1e3, "ms");
  server->Shutdown();
}
BENCHMARK(BM_RemoteRoomFetch20Objects)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hl::store

BENCHMARK_MAIN();
