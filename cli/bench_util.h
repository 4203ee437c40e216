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

// User + system CPU time of this process [s].
double ProcessCpuSeconds();
double Seconds(std::chrono::steady_clock::time_point start);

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

}  // namespace hl::cli
