#include "cli/bench_util.h"

#include <sys/resource.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/layout/in_process.h"
#include "core/priors/learn.h"
#include "store/caching_prior_source.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {

namespace {

double CpuSeconds(int who) {
  rusage usage{};
  getrusage(who, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

}  // namespace

double ProcessCpuSeconds() { return CpuSeconds(RUSAGE_SELF); }
double ChildrenCpuSeconds() { return CpuSeconds(RUSAGE_CHILDREN); }

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string FreshBenchDir(const std::string& dir_flag, const std::string& name) {
  namespace fs = std::filesystem;
  std::string dir =
      dir_flag.empty()
          ? (fs::temp_directory_path() / absl::StrCat("hyperlayout-", name, "-", getpid())).string()
          : dir_flag;
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  return dir;
}

std::unique_ptr<process::ChildProcess> StartSelf(std::vector<std::string> args,
                                                 const std::string& log) {
  args.insert(args.begin(), process::SelfExecutable());
  process::ChildOptions options;
  options.stdout_path = log;
  options.stop_signal = SIGTERM;
  options.stop_grace = absl::Seconds(5);
  return std::make_unique<process::ChildProcess>(std::move(args), std::move(options));
}

absl::StatusOr<BenchCorpus> MakeBenchCorpus(const std::string& dir, int rooms) {
  BenchCorpus out;
  out.corpus_dir = dir + "/corpus";
  out.store_dir = dir + "/store";
  corpus::CorpusOptions corpus_options;
  corpus_options.rooms = rooms;
  const corpus::Corpus corpus = corpus::GenerateCorpus(corpus_options);
  if (absl::Status s = corpus::WriteCorpus(corpus, out.corpus_dir); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
      store::OpenRocksDbStore(out.store_dir);
  if (!opened.ok()) return opened.status();
  out.store = *std::move(opened);
  const priors::LearnedPriors learned = priors::LearnPriors(corpus.rooms, corpus.catalog, {});
  if (auto r = store::PublishLearnedPriors(*out.store, learned, corpus.catalog); !r.ok()) {
    return r.status();
  }
  absl::StatusOr<coordinator::Dataset> dataset =
      coordinator::ReadDataset(out.corpus_dir + "/rooms");
  if (!dataset.ok()) return dataset.status();
  out.dataset = *std::move(dataset);
  for (const auto& scene : out.dataset.scenes) {
    if (!scene.ok()) continue;
    for (const auto& r : scene->rooms) {
      if (r.ok()) out.rooms.push_back(r->room);
    }
  }
  return out;
}

int Cores() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

EngineRun TimeEngineAlone(store::PriorStore& store, const std::vector<scene::Room>& rooms,
                          int cores) {
  const store::CachingPriorSource cached(&store);
  tbb::task_arena arena(cores);
  std::atomic<int64_t> engine_us{0};
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = ProcessCpuSeconds();
  arena.execute([&] {
    base::ParallelFor(size_t{0}, rooms.size(), [&](size_t i) {
      absl::StatusOr<scene::RoomLayout> layout = layout::LayoutRoomInProcess(
          rooms[i], cached, &store, {}, {}, base::SeedFor(kSeed, rooms[i].id, 0));
      if (layout.ok()) engine_us += layout->stats.total_us;
    });
  });
  const double s = Seconds(start);
  EngineRun run;
  run.rooms_per_s = static_cast<double>(rooms.size()) / s;
  run.cpu_per_wall = (ProcessCpuSeconds() - cpu0) / s;
  run.ms_per_room =
      static_cast<double>(engine_us.load()) * 1e-3 / static_cast<double>(rooms.size());
  return run;
}

}  // namespace hl::cli
