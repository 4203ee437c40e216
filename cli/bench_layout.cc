#include "cli/bench_layout.h"

#include <chrono>
#include <filesystem>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/bench_util.h"
#include "core/base/env.h"
#include "spdlog/spdlog.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

namespace fs = std::filesystem;

// The 5,000 rooms/s and 0.7 x engine that `layout` is held to (issue 11).
constexpr double kLayoutRoomsPerSecond = 5000;
constexpr double kLayoutShareOfEngine = 0.7;

}  // namespace

int RunLayoutBench(int rooms, int rounds, const std::string& dir_flag) {
  spdlog::set_level(spdlog::level::warn);
  const std::string dir = FreshBenchDir(dir_flag, "layout-bench");
  absl::StatusOr<BenchCorpus> corpus = MakeBenchCorpus(dir, rooms);
  if (!corpus.ok()) {
    absl::FPrintF(stderr, "bench: %s\n", corpus.status().ToString());
    return 1;
  }
  const int cores = Cores();
  // A first pass generates the hyper-relations the rooms wait for, so that every run below reads
  // the same store.
  (void)TimeEngineAlone(*corpus->store, corpus->rooms, cores);
  std::vector<double> engine_runs;
  engine_runs.reserve(static_cast<size_t>(rounds));
  for (int r = 0; r < rounds; ++r) {
    engine_runs.push_back(TimeEngineAlone(*corpus->store, corpus->rooms, cores).rooms_per_s);
  }
  corpus->store.reset();  // `layout` opens it

  const std::string in = corpus->corpus_dir + "/rooms";
  const size_t files =
      base::Env::Default()->ListJsonFiles(in).value_or(std::vector<std::string>{}).size();
  std::vector<double> layout_runs, busy;
  for (int r = 0; r < rounds; ++r) {
    const std::string out = absl::StrCat(dir, "/out-", r);
    const std::string log = absl::StrCat(dir, "/layout-", r, ".log");
    const double cpu0 = ChildrenCpuSeconds();
    const auto start = std::chrono::steady_clock::now();
    const std::unique_ptr<process::ChildProcess> layout = StartSelf(
        {"layout", "--store", corpus->store_dir, "--in", in, "--out", out, "--no-previews"}, log);
    const int code = layout->Wait(absl::Minutes(30));
    const double s = Seconds(start);
    const size_t written = base::Env::Default()
                               ->ListJsonFiles(out + "/layouts")
                               .value_or(std::vector<std::string>{})
                               .size();
    if (code != 0 || written != files) {
      absl::FPrintF(stderr, "bench: layout exited with %d and wrote %d of %d files (see %s)\n",
                    code, written, files, log);
      return 1;
    }
    layout_runs.push_back(static_cast<double>(corpus->rooms.size()) / s);
    busy.push_back((ChildrenCpuSeconds() - cpu0) / s);
  }

  const double engine = Median(engine_runs);
  const double end_to_end = Median(layout_runs);
  const double share = end_to_end / engine;
  absl::PrintF("bench --layout: %d rooms in %d files, %d cores, medians of %d runs\n",
               corpus->rooms.size(), files, cores, rounds);
  absl::PrintF("%-64s %10s %8s\n", "", "rooms/s", "ratio");
  absl::PrintF("%-64s %10.0f %8.2f\n", "engine alone (in this process, priors cached)", engine,
               1.0);
  absl::PrintF("%-64s %10.0f %8.2f\n",
               "layout end to end (process, read, lay out, write; no previews)", end_to_end, share);
  absl::PrintF("busy cores of layout: %.2f of %d\n", Median(busy), cores);
  absl::PrintF("budgets: layout >= %.0f rooms/s: %s; layout >= %.2f x engine: %s\n",
               kLayoutRoomsPerSecond, end_to_end >= kLayoutRoomsPerSecond ? "PASS" : "FAIL",
               kLayoutShareOfEngine, share >= kLayoutShareOfEngine ? "PASS" : "FAIL");
  std::error_code ec;
  if (dir_flag.empty()) fs::remove_all(dir, ec);
  return 0;
}

}  // namespace hl::cli
