// What `bench` and `bench --scale` share: timing, child `hyperlayout` processes, and the corpus
// and learnt store they lay out.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "coordinator/room_intake.h"
#include "core/scene/scene.h"
#include "store/prior_store.h"

namespace hl::cli {

// User + system CPU time of this process [s].
double ProcessCpuSeconds();
double Seconds(std::chrono::steady_clock::time_point start);

// A `hyperlayout` child process (this binary) with stdout and stderr to `log`; SIGTERM and reaped
// on destruction.
struct ChildProcess {
  ChildProcess(const std::vector<std::string>& args, const std::string& log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  pid_t pid = -1;
};

// The port a server wrote to `path` (--port-file), waiting up to 20 s; 0 when none came.
int WaitPort(const std::string& path);

// A process's peak resident set (VmHWM) and current one (VmRSS) in bytes; 0 when unknown.
int64_t PeakResidentBytes(pid_t pid);
// The bytes of the regular files under `dir`.
int64_t DirectoryBytes(const std::string& dir);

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
