// What `bench` and `bench --scale` share: timing, child `hyperlayout` processes, and the corpus
// and learnt store they lay out.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/room_intake.h"
#include "core/scene/scene.h"
#include "process/child_process.h"
#include "store/prior_store.h"

namespace hl::cli {

// The job seed of every benchmark run.
inline constexpr uint64_t kSeed = 1;

// The cores this process may use (at least 1).
int Cores();

// User + system CPU time of this process, and of its reaped children [s].
double ProcessCpuSeconds();
double ChildrenCpuSeconds();
double Seconds(std::chrono::steady_clock::time_point start);
// The median of `values` (not empty); the mean of the middle two for an even count.
double Median(std::vector<double> values);

// The work folder of a benchmark: `dir_flag`, or <temp>/hyperlayout-<name>-<pid> when it is
// empty; emptied and created.
std::string FreshBenchDir(const std::string& dir_flag, const std::string& name);

// This binary with `args` as a child process, stdout and stderr to `log`; stopped with SIGTERM (5 s
// grace, then SIGKILL) and reaped on destruction.
std::unique_ptr<process::ChildProcess> StartSelf(std::vector<std::string> args,
                                                 const std::string& log);

// A generated corpus of `rooms` rooms written under `dir`/corpus, priors learnt from it and
// published into the RocksDB store `dir`/store, and its rooms as read back from the files.
struct BenchCorpus {
  std::string corpus_dir, store_dir;
  std::unique_ptr<store::PriorStore> store;
  coordinator::Dataset dataset;
  std::vector<scene::Room> rooms;
};
[[nodiscard]] absl::StatusOr<BenchCorpus> MakeBenchCorpus(const std::string& dir, int rooms);

// One pass of the engine alone over `rooms` on `cores` TBB threads, priors cached in this process
// from `store` (hyper-relations it lacks are generated into it).
struct EngineRun {
  double rooms_per_s = 0;
  double cpu_per_wall = 0;  // busy cores
  double ms_per_room = 0;   // the engine's own time per room (LayoutStats.total_us), mean
};
EngineRun TimeEngineAlone(store::PriorStore& store, const std::vector<scene::Room>& rooms,
                          int cores);

}  // namespace hl::cli
