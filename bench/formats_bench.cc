// Formats and corpus throughput (issue 2): SK-format read rate (MB/s) over corpus room files, from
// memory and from disk, the reference demo house, layout write-back, and corpus generation
// (rooms/s).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/base/env.h"
#include "core/corpus/corpus.h"
#include "core/formats/sk_format.h"

namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  return hl::base::Env::Default()->ReadFile(path.string()).value_or("");
}

// A 500-room corpus written once per process into a temporary folder.
struct CorpusFiles {
  fs::path dir;
  std::vector<fs::path> paths;
  std::vector<std::string> texts;
  int64_t bytes = 0;

  CorpusFiles() {
    dir = fs::temp_directory_path() / ("hl_formats_bench_corpus_" + std::to_string(::getpid()));
    const hl::corpus::Corpus corpus = hl::corpus::GenerateCorpus({.rooms = 500, .seed = 1});
    if (!hl::corpus::WriteCorpus(corpus, dir.string()).ok()) std::abort();
    absl::StatusOr<std::vector<std::string>> listed =
        hl::base::Env::Default()->ListJsonFiles((dir / "rooms").string());
    if (!listed.ok()) std::abort();
    paths.assign(listed->begin(), listed->end());
    for (const auto& p : paths) {
      texts.push_back(Slurp(p));
      bytes += static_cast<int64_t>(texts.back().size());
    }
  }
  ~CorpusFiles() { fs::remove_all(dir); }
};

const CorpusFiles& Files() {
  static CorpusFiles* files = new CorpusFiles();
  return *files;
}

void BM_ParseSkCorpusFromMemory(benchmark::State& state) {
  const CorpusFiles& files = Files();
  size_t rooms = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < files.texts.size(); ++i) {
      auto scene = hl::formats::ParseSkScene(files.texts[i], files.paths[i].filename().string());
      if (!scene.ok()) state.SkipWithError("parse failed");
      rooms += scene->rooms.size();
      benchmark::DoNotOptimize(scene);
    }
  }
  state.SetBytesProcessed(state.iterations() * files.bytes);
  state.counters["rooms/s"] =
      benchmark::Counter(static_cast<double>(rooms), benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * files.bytes) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseSkCorpusFromMemory)->Unit(benchmark::kMillisecond);

void BM_ReadSkCorpusFiles(benchmark::State& state) {
  const CorpusFiles& files = Files();
  for (auto _ : state) {
    for (const fs::path& p : files.paths) {
      auto scene = hl::formats::ReadSkFile(p.string());
      if (!scene.ok()) state.SkipWithError("read failed");
      benchmark::DoNotOptimize(scene);
    }
  }
  state.SetBytesProcessed(state.iterations() * files.bytes);
  state.counters["MB/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * files.bytes) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadSkCorpusFiles)->Unit(benchmark::kMillisecond);

// The folder of reference-format data: $HL_REFERENCE_DIR when set (real data can be measured by
// pointing it at a folder of the same layout), else the repository's own tests/data/reference.
// Printed once.
const fs::path& ReferenceDir() {
  static const fs::path* dir = [] {
    const char* env = std::getenv("HL_REFERENCE_DIR");
    auto* d = new fs::path(env != nullptr && *env != '\0' ? env : HL_DEFAULT_REFERENCE_DIR);
    std::fprintf(stderr, "formats_bench: reference data from %s%s\n", d->c_str(),
                 env != nullptr && *env != '\0' ? " (HL_REFERENCE_DIR)" : "");
    return d;
  }();
  return *dir;
}

void BM_ParseReferenceDemoHouse(benchmark::State& state) {
  const fs::path path = ReferenceDir() / "scenes/demo.json";
  const std::string text = Slurp(path);
  if (text.empty()) {
    state.SkipWithError(("cannot read " + path.string()).c_str());
    return;
  }
  for (auto _ : state) {
    auto scene = hl::formats::ParseSkScene(text, "demo.json");
    benchmark::DoNotOptimize(scene);
  }
  state.counters["MB/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * text.size()) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseReferenceDemoHouse)->Unit(benchmark::kMicrosecond);

void BM_WriteSkRoomLayout(benchmark::State& state) {
  const CorpusFiles& files = Files();
  std::vector<hl::formats::SkRoom> rooms;
  for (size_t i = 0; i < 100; ++i)
    rooms.push_back(*hl::formats::ParseSkScene(files.texts[i], "x.json")->rooms[0]);
  std::vector<hl::scene::RoomLayout> layouts;
  for (const auto& r : rooms) {
    hl::scene::RoomLayout layout;
    layout.room_id = r.room.id;
    for (const auto& o : r.room.objects) {
      hl::scene::Transform t = o.transform;
      t.x += 0.1;
      layout.objects.push_back({o.id, t, true, 0, "", *o.local_bbox});
    }
    layouts.push_back(std::move(layout));
  }
  int64_t bytes = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < rooms.size(); ++i) {
      auto out = hl::formats::WriteSkRoom(rooms[i].source_json, layouts[i]);
      bytes += static_cast<int64_t>(out->size());
      benchmark::DoNotOptimize(out);
    }
  }
  state.counters["rooms/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * rooms.size()), benchmark::Counter::kIsRate);
  state.counters["MB/s"] =
      benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WriteSkRoomLayout)->Unit(benchmark::kMillisecond);

void BM_GenerateCorpus(benchmark::State& state) {
  const int rooms = static_cast<int>(state.range(0));
  uint64_t seed = 1;
  for (auto _ : state) {
    auto corpus = hl::corpus::GenerateCorpus({.rooms = rooms, .seed = seed++});
    benchmark::DoNotOptimize(corpus);
  }
  state.counters["rooms/s"] = benchmark::Counter(static_cast<double>(state.iterations() * rooms),
                                                 benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateCorpus)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_WriteCorpus(benchmark::State& state) {
  const hl::corpus::Corpus corpus = hl::corpus::GenerateCorpus({.rooms = 1000, .seed = 1});
  const fs::path dir =
      fs::temp_directory_path() / ("hl_formats_bench_write_" + std::to_string(::getpid()));
  for (auto _ : state) {
    if (!hl::corpus::WriteCorpus(corpus, dir.string()).ok()) state.SkipWithError("write failed");
  }
  state.counters["rooms/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * corpus.rooms.size()), benchmark::Counter::kIsRate);
  fs::remove_all(dir);
}
BENCHMARK(BM_WriteCorpus)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
