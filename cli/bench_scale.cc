#include "cli/bench_scale.h"

#include <grpcpp/grpcpp.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "cli/bench_util.h"
#include "codec/codec.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/layout/in_process.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "spdlog/spdlog.h"
#include "store/caching_prior_source.h"

namespace hl::cli {
namespace {

namespace fs = std::filesystem;
namespace v1 = ::hyperlayout::v1;

constexpr int kCorpusRooms = 1000;
constexpr int kRoomsPerMessage = 64;

struct ScaleRun {
  double seconds = 0;
  int64_t results = 0;
  int64_t failed = 0;
  int64_t coordinator_peak_bytes = 0;
  int64_t journal_bytes = 0;
  double coordinator_cpu_s = 0, workers_cpu_s = 0;  // over the job
};

// The engine alone over `rooms`, every core, priors cached: rooms/s (after a warm-up pass that
// generates the missing hyper-relations, as the cluster's first rooms do).
// Streams `total` rooms (base[i % n] under the id "<id>~<i>") as job `job_id`, and reads its
// events until the summary, counting results. Holds one message of rooms at a time.
absl::Status RunJob(const std::shared_ptr<grpc::Channel>& channel, const std::string& job_id,
                    const std::vector<v1::Room>& base, int64_t total, ScaleRun* run) {
  auto stub = v1::LayoutService::NewStub(channel);
  const auto start = std::chrono::steady_clock::now();
  grpc::ClientContext submit_context;
  v1::SubmitJobResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::SubmitJobRequest>> writer =
      stub->SubmitJob(&submit_context, &response);
  v1::SubmitJobRequest first;
  first.mutable_options()->set_job_id(job_id);
  first.mutable_options()->set_seed(kSeed);
  if (!writer->Write(first)) return absl::UnavailableError("SubmitJob: the stream broke");
  absl::Status submit_status;
  std::thread submitter([&] {
    for (int64_t i = 0; i < total; i += kRoomsPerMessage) {
      v1::SubmitJobRequest request;
      for (int64_t k = i; k < std::min(total, i + kRoomsPerMessage); ++k) {
        v1::SubmitRoom* room = request.mutable_rooms()->add_rooms();
        *room->mutable_room() = base[static_cast<size_t>(k) % base.size()];
        room->mutable_room()->set_id(absl::StrCat(room->room().id(), "~", k));
      }
      if (!writer->Write(request)) break;
    }
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    if (!s.ok()) submit_status = absl::UnavailableError("SubmitJob: " + s.error_message());
  });
  // The job exists once its options are in: the events stream can start.
  bool finished = false;
  uint64_t next = 1;
  for (int attempt = 0; attempt < 50 && !finished; ++attempt) {
    grpc::ClientContext events_context;
    v1::StreamJobEventsRequest request;
    request.set_job_id(job_id);
    request.set_from_sequence(next);
    auto reader = stub->StreamJobEvents(&events_context, request);
    v1::JobEventBatch batch;
    while (reader->Read(&batch)) {
      for (const v1::JobEvent& e : batch.events()) {
        if (e.sequence() > 0) next = e.sequence() + 1;
        if (e.has_room()) {
          ++run->results;
          if (e.room().has_error()) ++run->failed;
        }
        if (e.has_summary()) finished = true;
      }
    }
    (void)reader->Finish();  // NotFound before the job exists: tried again below
    if (!finished) absl::SleepFor(absl::Milliseconds(100));  // NotFound before the job exists
  }
  submitter.join();
  run->seconds = Seconds(start);
  if (!submit_status.ok()) return submit_status;
  if (!finished) return absl::UnavailableError("the job's events ended before its summary");
  return absl::OkStatus();
}

}  // namespace

int RunScaleBench(int64_t rooms, const std::string& dir_flag) {
  spdlog::set_level(spdlog::level::warn);
  const std::string dir = FreshBenchDir(dir_flag, "scale");
  absl::StatusOr<BenchCorpus> corpus = MakeBenchCorpus(dir, kCorpusRooms);
  if (!corpus.ok()) {
    absl::FPrintF(stderr, "bench: %s\n", corpus.status().ToString());
    return 1;
  }
  (void)TimeEngineAlone(*corpus->store, corpus->rooms, Cores());  // warm-up
  const double engine = TimeEngineAlone(*corpus->store, corpus->rooms, Cores()).rooms_per_s;
  corpus->store.reset();  // the coordinators open it
  std::vector<v1::Room> base;
  for (const scene::Room& r : corpus->rooms) codec::RoomToProto(r, &base.emplace_back());
  absl::PrintF(
      "bench --scale: %d rooms per job (a %d-room corpus cycled), engine alone %.0f rooms/s "
      "(%.1f us of CPU per room)\n",
      rooms, base.size(), engine, 1e6 * Cores() / engine);
  absl::PrintF("%-28s %10s %8s %8s %16s %12s %8s %21s\n", "cluster", "rooms/s", "ratio", "seconds",
               "coordinator peak", "journal", "failed", "CPU us/room coord+wkr");
  struct Shape {
    int workers, slots;
  };
  for (const auto [workers, slots] : {Shape{1, 2}, Shape{2, 1}}) {
    const std::string name = absl::StrFormat("%dx%d", workers, slots);
    const std::string state = absl::StrCat(dir, "/state-", name);
    const std::string port_file = absl::StrCat(dir, "/port-", name);
    const std::unique_ptr<process::ChildProcess> coordinator =
        StartSelf({"coordinator", "--listen", "127.0.0.1:0", "--store", corpus->store_dir,
                   "--state", state, "--port-file", port_file},
                  absl::StrCat(dir, "/coordinator-", name, ".log"));
    const int port = process::WaitForPortFile(port_file);
    if (port == 0) {
      absl::FPrintF(stderr, "bench: the coordinator did not start (see %s/coordinator-%s.log)\n",
                    dir, name);
      return 1;
    }
    std::vector<std::unique_ptr<process::ChildProcess>> children;
    children.reserve(static_cast<size_t>(workers));
    for (int i = 0; i < workers; ++i) {
      children.push_back(StartSelf({"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                    "--slots", absl::StrCat(slots)},
                                   absl::StrCat(dir, "/worker-", name, "-", i, ".log")));
    }
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);
    auto channel = grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", port),
                                             grpc::InsecureChannelCredentials(), args);
    ScaleRun run;
    auto workers_cpu = [&] {
      double cpu = 0;
      for (const auto& child : children) cpu += process::CpuSeconds(child->pid());
      return cpu;
    };
    const double coordinator_cpu_before = process::CpuSeconds(coordinator->pid());
    const double workers_cpu_before = workers_cpu();
    if (absl::Status s = RunJob(channel, "scale", base, rooms, &run); !s.ok()) {
      absl::FPrintF(stderr, "bench: %s cluster: %s\n", name, s.ToString());
      return 1;
    }
    run.coordinator_cpu_s = process::CpuSeconds(coordinator->pid()) - coordinator_cpu_before;
    run.workers_cpu_s = workers_cpu() - workers_cpu_before;
    run.coordinator_peak_bytes = process::PeakResidentBytes(coordinator->pid());
    run.journal_bytes = process::DirectoryBytes(state);
    const double per_s = static_cast<double>(run.results) / run.seconds;
    const double per_room_us = 1e6 / static_cast<double>(std::max<int64_t>(1, run.results));
    absl::PrintF("%-28s %10.0f %8.2f %8.1f %13.1f MB %9.1f MB %8d %14.1f+%.1f\n",
                 absl::StrFormat("%d worker%s x %d slot%s", workers, workers > 1 ? "s" : "", slots,
                                 slots > 1 ? "s" : ""),
                 per_s, per_s / engine, run.seconds,
                 static_cast<double>(run.coordinator_peak_bytes) / 1e6,
                 static_cast<double>(run.journal_bytes) / 1e6, run.failed,
                 run.coordinator_cpu_s * per_room_us, run.workers_cpu_s * per_room_us);
    std::fflush(stdout);
    if (run.results != rooms) {
      absl::FPrintF(stderr, "bench: %s cluster: %d results for %d rooms\n", name, run.results,
                    rooms);
      return 1;
    }
  }
  std::error_code ec;
  if (dir_flag.empty()) fs::remove_all(dir, ec);
  return 0;
}

}  // namespace hl::cli
