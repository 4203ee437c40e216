// `hyperlayout bench`: cluster throughput against the engine alone (design 9). Figures: rooms/s of
// the engine in this process, of the embedded cluster, and of a multi-process cluster on loopback
// with 1 and 2 workers, latency by crowding bucket, and the coordinator's dispatch rate with no-op
// tasks. Ratios are against the engine-alone baseline measured in the same run.
#include <grpcpp/grpcpp.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "cli/bench_layout.h"
#include "cli/bench_scale.h"
#include "cli/bench_util.h"
#include "cli/command.h"
#include "cli/embedded.h"
#include "coordinator/job_client.h"
#include "coordinator/room_intake.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "core/corpus/corpus.h"
#include "core/layout/in_process.h"
#include "core/priors/learn.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"
#include "rpc/transport.h"
#include "spdlog/spdlog.h"
#include "store/caching_prior_source.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

namespace fs = std::filesystem;

struct BenchFlags {
  int rooms = 2000;
  std::string dir;  // empty: a folder under the system temp directory
  int noop_tasks = 100000;
  int rounds = 5;
  bool skip_processes = false;
  std::string tls_dir;  // scripts/dev-certs.sh's files: also time a secured 2-worker cluster
  bool json = false;    // the figures as one JSON object on stdout, the text on stderr
  int64_t scale = 0;    // > 0: only `bench --scale` (cli/bench_scale.h) with this many rooms
  int layout = 0;       // > 0: only `bench --layout` (cli/bench_layout.h) with this many rooms
};

struct Figure {
  std::string name;
  double rooms_per_s = 0;
  double seconds = 0;
};

// `bench --json`: the figures of the text report, for scripts and dashboards.
struct BenchJson {
  int rooms = 0;
  int cores = 0;
  std::vector<Figure> figures;  // figures[0] is the engine alone: ratios are to it
  double embedded_ratio = 0;    // embedded cluster / engine alone, median of the rounds
  double dispatch_per_s = 0;
  double secured_ratio = 0;  // secured / plaintext 2-worker cluster; 0 when not timed
  std::vector<std::string> cold_jobs;
  std::vector<layout::CrowdingBucket> buckets;
};

std::string WriteBenchJson(const BenchJson& b) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> w(buffer);
  w.StartObject();
  w.Key("rooms");
  w.Int(b.rooms);
  w.Key("cores");
  w.Int(b.cores);
  w.Key("configurations");
  w.StartArray();
  for (size_t i = 0; i < b.figures.size(); ++i) {
    const Figure& f = b.figures[i];
    w.StartObject();
    w.Key("name");
    w.String(f.name.c_str());
    w.Key("rooms_per_s");
    w.Double(f.rooms_per_s);
    w.Key("seconds");
    w.Double(f.seconds);
    w.Key("ratio");
    w.Double(i == 1 ? b.embedded_ratio : f.rooms_per_s / b.figures[0].rooms_per_s);
    w.EndObject();
  }
  w.EndArray();
  w.Key("embedded_ratio");
  w.Double(b.embedded_ratio);
  w.Key("dispatch_tasks_per_s");
  w.Double(b.dispatch_per_s);
  if (b.secured_ratio > 0) {
    w.Key("secured_ratio");
    w.Double(b.secured_ratio);
  }
  w.Key("cold_first_jobs");
  w.StartArray();
  for (const std::string& c : b.cold_jobs) w.String(c.c_str());
  w.EndArray();
  w.Key("crowding");
  w.StartArray();
  for (const layout::CrowdingBucket& k : b.buckets) {
    w.StartObject();
    w.Key("crowding_lo");
    w.Double(k.crowding_lo);
    w.Key("crowding_hi");
    w.Double(k.crowding_hi);
    w.Key("rooms");
    w.Int(k.rooms);
    w.Key("p50_ms");
    w.Double(k.p50_ms);
    w.Key("p90_ms");
    w.Double(k.p90_ms);
    w.Key("p99_ms");
    w.Double(k.p99_ms);
    w.Key("max_ms");
    w.Double(k.max_ms);
    w.EndObject();
  }
  w.EndArray();
  w.Key("budgets");
  w.StartObject();
  w.Key("embedded_ratio_at_least_0_80");
  w.Bool(b.embedded_ratio >= 0.8);
  w.Key("dispatch_at_least_20000_per_s");
  w.Bool(b.dispatch_per_s >= 20000);
  w.EndObject();
  w.EndObject();
  return buffer.GetString();
}

// 1. The engine alone: TimeEngineAlone (cli/bench_util.h).

// 2. The embedded cluster: one worker per core over in-process channels, the client's stream of
// rooms included.
struct EmbeddedRun {
  double rooms_per_s = 0;
  int workers = 0;
  double cpu_per_wall = 0;
  double engine_ms_per_room = 0;
  std::vector<layout::CrowdingBucket> buckets;
};
absl::StatusOr<EmbeddedRun> TimeEmbedded(store::PriorStore& prior_store,
                                         const coordinator::Dataset& dataset, size_t rooms) {
  coordinator::EmbeddedOptions options;
  HL_ASSIGN_OR_RETURN(std::unique_ptr<coordinator::EmbeddedCluster> cluster,
                      coordinator::EmbeddedCluster::Start(&prior_store, options));
  EmbeddedRun run;
  run.workers = cluster->workers();
  coordinator::JobClientOptions client;
  client.job.set_seed(kSeed);
  // A first job warms the workers' prior caches (the engine-alone figure reads a local store):
  // the timed second job is the steady state of a running cluster.
  HL_RETURN_IF_ERROR(
      coordinator::RunJobClient(cluster->channel(), dataset, nullptr, client).status());
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = ProcessCpuSeconds();
  HL_ASSIGN_OR_RETURN(coordinator::JobClientReport report,
                      coordinator::RunJobClient(cluster->channel(), dataset, nullptr, client));
  const double s = Seconds(start);
  run.cpu_per_wall = (ProcessCpuSeconds() - cpu0) / s;
  run.buckets = layout::BucketByCrowding(report.records);
  int64_t engine_us = 0;
  for (const auto& r : report.records) engine_us += r.stats.total_us;
  run.engine_ms_per_room = static_cast<double>(engine_us) * 1e-3 / static_cast<double>(rooms);
  run.rooms_per_s = static_cast<double>(rooms) / s;
  return run;
}

// Alternating rounds of 1 and 2: a round's two runs are back to back, so the machine's other load
// hits both alike. Figures are medians over the rounds, the ratio the median of the rounds'
// ratios. A first, untimed round warms the process (the allocator's heaps, gRPC's and TBB's
// threads), as a running cluster is warm. Prints the rounds; returns the two figures.
struct RoundsResult {
  std::vector<Figure> figures;  // engine alone, embedded cluster
  double embedded_ratio = 0;
  std::vector<layout::CrowdingBucket> buckets;  // of the last embedded run
};
absl::StatusOr<RoundsResult> RunRounds(store::PriorStore& prior_store, const BenchCorpus& corpus,
                                       int cores, int rounds, std::FILE* text) {
  const size_t n = corpus.rooms.size();
  const EngineRun warm_engine = TimeEngineAlone(prior_store, corpus.rooms, cores);
  HL_ASSIGN_OR_RETURN(const EmbeddedRun warm_embedded,
                      TimeEmbedded(prior_store, corpus.dataset, n));
  absl::FPrintF(text,
                "warm-up round, not counted (rooms/s): engine alone %.0f, embedded cluster %.0f\n",
                warm_engine.rooms_per_s, warm_embedded.rooms_per_s);
  std::vector<double> engine_runs, embedded_runs, ratios;
  EngineRun engine;
  EmbeddedRun embedded;
  for (int round = 0; round < rounds; ++round) {
    engine = TimeEngineAlone(prior_store, corpus.rooms, cores);
    HL_ASSIGN_OR_RETURN(embedded, TimeEmbedded(prior_store, corpus.dataset, n));
    engine_runs.push_back(engine.rooms_per_s);
    embedded_runs.push_back(embedded.rooms_per_s);
    ratios.push_back(embedded.rooms_per_s / engine.rooms_per_s);
  }
  absl::FPrintF(text, "rounds (rooms/s, engine alone / embedded cluster = ratio):");
  for (size_t r = 0; r < ratios.size(); ++r) {
    absl::FPrintF(text, " %.0f/%.0f=%.2f", engine_runs[r], embedded_runs[r], ratios[r]);
  }
  absl::FPrintF(text, "\n");
  absl::FPrintF(
      text, "busy cores (CPU s per wall s, last round): engine alone %.2f, embedded cluster %.2f\n",
      engine.cpu_per_wall, embedded.cpu_per_wall);
  absl::FPrintF(
      text,
      "engine time per room (mean, last round): engine alone %.3f ms, in the embedded cluster "
      "%.3f ms\n",
      engine.ms_per_room, embedded.engine_ms_per_room);
  RoundsResult result;
  const double engine_median = Median(engine_runs);
  const double embedded_median = Median(embedded_runs);
  result.figures.push_back({absl::StrFormat("engine alone (%d threads)", cores), engine_median,
                            static_cast<double>(n) / engine_median});
  result.figures.push_back({absl::StrFormat("embedded cluster (%d workers)", embedded.workers),
                            embedded_median, static_cast<double>(n) / embedded_median});
  result.embedded_ratio = Median(ratios);
  result.buckets = std::move(embedded.buckets);
  return result;
}

// 3. The coordinator's dispatch rate: no-op tasks to `cores` in-process workers. Tasks/s.
absl::StatusOr<double> TimeDispatch(int cores, int tasks) {
  coordinator::CoordinatorOptions options;
  options.listen = "";
  absl::StatusOr<std::unique_ptr<coordinator::Coordinator>> started =
      coordinator::Coordinator::Start(options);
  if (!started.ok() || !(*started)->WaitRecovered().ok()) {
    return absl::UnavailableError("the coordinator did not start");
  }
  coordinator::Coordinator* c = started->get();
  std::vector<std::unique_ptr<worker::Worker>> workers;
  for (int i = 0; i < cores; ++i) {
    worker::WorkerOptions w;
    w.channel_factory = [c] { return c->InProcessChannel(); };
    w.slots = 1;
    w.prefetch = 512;
    w.worker_id = absl::StrCat("noop-", i);
    w.prior_access = [](const std::shared_ptr<grpc::Channel>&)
        -> absl::StatusOr<std::unique_ptr<worker::PriorAccess>> {
      static auto* empty = store::NewMemoryStore().release();
      return std::unique_ptr<worker::PriorAccess>(new worker::LocalPriorAccess(empty, empty));
    };
    workers.push_back(std::make_unique<worker::Worker>(std::move(w)));
    workers.back()->Start();
  }
  size_t registered = 0;
  for (int i = 0; i < 500 && static_cast<int>(registered) < cores; ++i) {
    c->WithScheduler([&](coordinator::Scheduler& s) { registered = s.workers(); });
    absl::SleepFor(absl::Milliseconds(10));
  }
  const auto start = std::chrono::steady_clock::now();
  c->WithScheduler([&](coordinator::Scheduler& s) { s.AddNoopTasks(tasks); });
  int64_t done = 0;
  while (done < tasks && Seconds(start) < 60) {
    absl::SleepFor(absl::Milliseconds(5));
    c->WithScheduler([&](coordinator::Scheduler& s) { done = s.noop_completed(); });
  }
  const double s = Seconds(start);
  for (auto& w : workers) w->Stop();
  c->Shutdown();
  return static_cast<double>(done) / s;
}

// 4. A multi-process cluster on loopback: a coordinator (serving the store) and `n` workers
// sharing the machine's `cores` slots (1 worker x 2 slots, 2 workers x 1 slot on 2 cores), secured
// with the files of `tls_dir` when `secure`. Two jobs: the first finds the workers connecting and
// their caches cold; the second, timed like the embedded cluster's, is the steady state.
struct LoopbackRun {
  Figure figure;
  std::string cold_job;  // "<n> workers <seconds>" of the first job
};
absl::StatusOr<LoopbackRun> TimeLoopbackCluster(const std::string& dir, const BenchCorpus& corpus,
                                                int n, int cores, bool secure,
                                                const std::string& tls_dir) {
  const int slots = std::max(1, cores / n);
  const std::string name = absl::StrCat(n, secure ? "-secure" : "");
  const std::string port_file = absl::StrCat(dir, "/port-", name);
  const std::string& t = tls_dir;
  std::vector<std::string> coordinator_args = {"coordinator", "--listen",       "127.0.0.1:0",
                                               "--store",     corpus.store_dir, "--port-file",
                                               port_file};
  std::vector<std::string> worker_tls;
  rpc::TransportOptions client_transport;
  if (secure) {
    coordinator_args.insert(coordinator_args.end(),
                            {"--tls-cert", t + "/server.pem", "--tls-key", t + "/server.key",
                             "--tls-client-ca", t + "/ca.pem", "--tokens", t + "/tokens"});
    worker_tls = {"--tls-ca",  t + "/ca.pem",     "--tls-cert",   t + "/worker.pem",
                  "--tls-key", t + "/worker.key", "--token-file", t + "/worker.token"};
    client_transport.tls_ca = t + "/ca.pem";
    absl::StatusOr<std::string> token = rpc::ReadClientToken(t + "/client.token");
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat("--tls-dir: ", token.status().message()));
    }
    client_transport.token = *token;
  }
  const std::unique_ptr<process::ChildProcess> coordinator =
      StartSelf(coordinator_args, absl::StrCat(dir, "/coordinator-", name, ".log"));
  const int port = process::WaitForPortFile(port_file);
  if (port == 0) {
    return absl::UnavailableError(
        absl::StrFormat("the coordinator did not start (see %s/coordinator-%s.log)", dir, name));
  }
  std::vector<std::unique_ptr<process::ChildProcess>> workers;
  workers.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> worker_args = {"worker", "--coordinator",
                                            absl::StrCat("127.0.0.1:", port), "--slots",
                                            absl::StrCat(slots)};
    worker_args.insert(worker_args.end(), worker_tls.begin(), worker_tls.end());
    workers.push_back(
        StartSelf(std::move(worker_args), absl::StrCat(dir, "/worker-", name, "-", i, ".log")));
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  HL_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel,
                      rpc::MakeChannel(absl::StrCat("127.0.0.1:", port), client_transport, args));
  coordinator::JobClientOptions client;
  client.job.set_seed(kSeed);
  double first_s = 0, s = 0;
  for (double* seconds : {&first_s, &s}) {
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<coordinator::JobClientReport> report =
        coordinator::RunJobClient(channel, corpus.dataset, nullptr, client);
    *seconds = Seconds(start);
    if (!report.ok()) {
      return absl::Status(report.status().code(),
                          absl::StrFormat("%d-worker cluster: %s", n, report.status().message()));
    }
  }
  const double rooms = static_cast<double>(corpus.rooms.size());
  LoopbackRun run;
  run.figure = {absl::StrFormat("loopback cluster, %d worker%s x %d slot%s%s", n, n > 1 ? "s" : "",
                                slots, slots > 1 ? "s" : "", secure ? ", TLS+mTLS+tokens" : ""),
                rooms / s, s};
  run.cold_job = absl::StrFormat("%d worker%s%s %.3f s", n, n > 1 ? "s" : "",
                                 secure ? " secured" : "", first_s);
  return run;
}

void PrintReport(const BenchJson& b, int noop_tasks, std::FILE* text) {
  const double base = b.figures[0].rooms_per_s;
  absl::FPrintF(text, "\n%-52s %12s %10s %10s\n", "configuration (medians)", "rooms/s", "seconds",
                "ratio");
  for (size_t i = 0; i < b.figures.size(); ++i) {
    const Figure& f = b.figures[i];
    absl::FPrintF(text, "%-52s %12.1f %10.3f %10.2f\n", f.name, f.rooms_per_s, f.seconds,
                  i == 1 ? b.embedded_ratio : f.rooms_per_s / base);
  }
  if (!b.cold_jobs.empty()) {
    absl::FPrintF(text, "loopback first jobs (workers connecting, caches cold): %s\n",
                  absl::StrJoin(b.cold_jobs, ", "));
  }
  if (b.secured_ratio > 0) {
    absl::FPrintF(text, "secured / plaintext 2-worker cluster: %.2f (budget >= 0.90: %s)\n",
                  b.secured_ratio, b.secured_ratio >= 0.9 ? "PASS" : "FAIL");
  }
  absl::FPrintF(
      text, "\ncoordinator dispatch, no-op tasks: %.0f tasks/s (%d tasks, %d in-process workers)\n",
      b.dispatch_per_s, noop_tasks, b.cores);
  absl::FPrintF(text, "\nlatency by crowding degree (embedded cluster, engine time per room):\n%s",
                layout::CrowdingTable(b.buckets));
  absl::FPrintF(
      text,
      "\nbudgets: embedded cluster >= 0.80 x engine: %.2f %s; dispatch >= 20000 tasks/s: %.0f %s\n",
      b.embedded_ratio, b.embedded_ratio >= 0.8 ? "PASS" : "FAIL", b.dispatch_per_s,
      b.dispatch_per_s >= 20000 ? "PASS" : "FAIL");
}

int RunBench(const BenchFlags& flags) {
  std::FILE* text = flags.json ? stderr : stdout;
  spdlog::set_level(spdlog::level::warn);  // one process: the component logs are noise here
  const std::string dir = FreshBenchDir(flags.dir, "bench");
  auto fail = [](const absl::Status& s) {
    absl::FPrintF(stderr, "bench: %s\n", s.ToString());
    return 1;
  };
  BenchJson json;
  json.cores = Cores();

  // Corpus and priors.
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<BenchCorpus> corpus = MakeBenchCorpus(dir, flags.rooms);
  if (!corpus.ok()) return fail(corpus.status());
  std::unique_ptr<store::PriorStore> prior_store = std::move(corpus->store);
  json.rooms = static_cast<int>(corpus->rooms.size());
  absl::FPrintF(text, "bench: %d rooms, priors learnt in %.2f s, %d cores\n", json.rooms,
                Seconds(t0), json.cores);
  std::fflush(stdout);

  // Warm-up: generates every missing hyper-relation once, so all runs below see the same store.
  {
    const store::CachingPriorSource cached(prior_store.get());
    tbb::task_arena arena(json.cores);
    arena.execute([&] {
      hl::base::ParallelFor(size_t{0}, corpus->rooms.size(), [&](size_t i) {
        const scene::Room& room = corpus->rooms[i];
        (void)layout::LayoutRoomInProcess(room, cached, prior_store.get(), {}, {},
                                          base::SeedFor(kSeed, room.id, 0));
      });
    });
  }

  absl::StatusOr<RoundsResult> rounds =
      RunRounds(*prior_store, *corpus, json.cores, flags.rounds, text);
  if (!rounds.ok()) return fail(rounds.status());
  json.figures = std::move(rounds->figures);
  json.embedded_ratio = rounds->embedded_ratio;
  json.buckets = std::move(rounds->buckets);

  absl::StatusOr<double> dispatch = TimeDispatch(json.cores, flags.noop_tasks);
  if (!dispatch.ok()) return fail(dispatch.status());
  json.dispatch_per_s = *dispatch;

  // The store goes to the coordinator processes.
  prior_store.reset();
  if (!flags.skip_processes) {
    double plain_2 = 0, secure_2 = 0;  // rooms/s of the 2-worker clusters
    std::vector<std::pair<int, bool>> clusters = {{1, false}, {2, false}};
    if (!flags.tls_dir.empty()) clusters.push_back({2, true});
    for (const auto& [n, secure] : clusters) {
      absl::StatusOr<LoopbackRun> run =
          TimeLoopbackCluster(dir, *corpus, n, json.cores, secure, flags.tls_dir);
      if (!run.ok()) return fail(run.status());
      json.figures.push_back(run->figure);
      json.cold_jobs.push_back(run->cold_job);
      if (n == 2) (secure ? secure_2 : plain_2) = run->figure.rooms_per_s;
    }
    if (secure_2 > 0 && plain_2 > 0) json.secured_ratio = secure_2 / plain_2;
  }

  PrintReport(json, flags.noop_tasks, text);
  if (flags.json) absl::PrintF("%s\n", WriteBenchJson(json));
  std::error_code ec;
  if (flags.dir.empty()) fs::remove_all(dir, ec);
  return 0;
}

HL_REGISTER_COMMAND("bench", 90, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<BenchFlags>();
  CLI::App* sub =
      app.add_subcommand("bench", "Cluster throughput against the engine alone, and dispatch rate");
  sub->add_option("--rooms", flags->rooms, "Corpus rooms to lay out")->check(CLI::PositiveNumber);
  sub->add_option("--dir", flags->dir, "Work directory (default: a temporary one, removed after)");
  sub->add_option("--noop-tasks", flags->noop_tasks, "No-op tasks for the dispatch figure")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rounds", flags->rounds, "Alternating engine/embedded rounds (medians)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--skip-processes", flags->skip_processes, "Leave out the multi-process clusters");
  sub->add_flag("--json", flags->json,
                "Print the figures as one JSON object on stdout (the text goes to stderr)");
  sub->add_option("--tls-dir", flags->tls_dir,
                  "Also time a secured 2-worker cluster with these files (scripts/dev-certs.sh)");
  sub->add_option("--scale", flags->scale,
                  "Instead: one job of this many rooms through loopback clusters, printing "
                  "rooms/s, the coordinator's peak memory and the journal's size")
      ->check(CLI::Range(int64_t{1}, int64_t{100'000'000}));
  sub->add_option("--layout", flags->layout,
                  "Instead: `layout` end to end on this many corpus rooms beside the engine alone "
                  "(--rounds runs of each)")
      ->check(CLI::Range(1, 10'000'000));
  sub->callback([flags, &exit_code] {
    if (flags->scale > 0) {
      exit_code = RunScaleBench(flags->scale, flags->dir);
    } else if (flags->layout > 0) {
      exit_code = RunLayoutBench(flags->layout, flags->rounds, flags->dir);
    } else {
      exit_code = RunBench(*flags);
    }
  });
});

}  // namespace
}  // namespace hl::cli
