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
#include "cli/bench_scale.h"
#include "cli/bench_util.h"
#include "cli/command.h"
#include "cli/embedded.h"
#include "coordinator/job_client.h"
#include "coordinator/room_intake.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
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
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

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

int RunBench(const BenchFlags& flags) {
  std::FILE* text = flags.json ? stderr : stdout;
  spdlog::set_level(spdlog::level::warn);  // one process: the component logs are noise here
  const std::string dir =
      flags.dir.empty()
          ? (fs::temp_directory_path() / absl::StrCat("hyperlayout-bench-", getpid())).string()
          : flags.dir;
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  // Corpus and priors.
  auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<BenchCorpus> made_corpus = MakeBenchCorpus(dir, flags.rooms);
  if (!made_corpus.ok()) {
    absl::FPrintF(stderr, "bench: %s\n", made_corpus.status().ToString());
    return 1;
  }
  const std::string& store_dir = made_corpus->store_dir;
  std::unique_ptr<store::PriorStore> prior_store = std::move(made_corpus->store);
  const coordinator::Dataset* dataset = &made_corpus->dataset;
  const std::vector<scene::Room>& rooms = made_corpus->rooms;
  absl::FPrintF(text, "bench: %d rooms, priors learnt in %.2f s, %d cores\n", rooms.size(),
                Seconds(t0), cores);
  std::fflush(stdout);

  // Warm-up: generates every missing hyper-relation once, so all runs below see the same store.
  const uint64_t seed = 1;
  const layout::LayoutOptions layout_options;
  {
    const store::CachingPriorSource cached(prior_store.get());
    tbb::task_arena arena(cores);
    arena.execute([&] {
      hl::base::ParallelFor(size_t{0}, rooms.size(), [&](size_t i) {
        (void)layout::LayoutRoomInProcess(rooms[i], cached, prior_store.get(), layout_options, {},
                                          base::SeedFor(seed, rooms[i].id, 0));
      });
    });
  }

  // 1. The engine alone: every core, priors cached in this process. Returns rooms/s.
  double engine_cpu_per_wall = 0;
  double engine_ms_per_room = 0;  // the engine's own time per room (LayoutStats.total_us), mean
  auto engine_alone = [&]() -> double {
    const store::CachingPriorSource cached(prior_store.get());
    tbb::task_arena arena(cores);
    std::atomic<int64_t> engine_us{0};
    auto start = std::chrono::steady_clock::now();
    const double cpu0 = ProcessCpuSeconds();
    arena.execute([&] {
      hl::base::ParallelFor(size_t{0}, rooms.size(), [&](size_t i) {
        absl::StatusOr<scene::RoomLayout> layout =
            layout::LayoutRoomInProcess(rooms[i], cached, prior_store.get(), layout_options, {},
                                        base::SeedFor(seed, rooms[i].id, 0));
        if (layout.ok()) engine_us += layout->stats.total_us;
      });
    });
    const double s = Seconds(start);
    engine_cpu_per_wall = (ProcessCpuSeconds() - cpu0) / s;
    engine_ms_per_room = engine_us.load() * 1e-3 / rooms.size();
    return rooms.size() / s;
  };
  // 2. The embedded cluster: one worker per core over in-process channels, the client's stream of
  // rooms included. Returns rooms/s (0 on error).
  std::vector<layout::CrowdingBucket> buckets;
  int embedded_workers = 0;
  double embedded_cpu_per_wall = 0;
  double embedded_engine_ms_per_room = 0;
  auto embedded = [&]() -> double {
    coordinator::EmbeddedOptions options;
    absl::StatusOr<std::unique_ptr<coordinator::EmbeddedCluster>> cluster =
        coordinator::EmbeddedCluster::Start(prior_store.get(), options);
    if (!cluster.ok()) {
      absl::FPrintF(stderr, "bench: %s\n", cluster.status().ToString());
      return 0;
    }
    embedded_workers = (*cluster)->workers();
    coordinator::JobClientOptions client;
    client.job.set_seed(seed);
    // A first job warms the workers' prior caches (the engine-alone figure reads a local store):
    // the timed second job is the steady state of a running cluster.
    absl::StatusOr<coordinator::JobClientReport> report =
        coordinator::RunJobClient((*cluster)->channel(), *dataset, nullptr, client);
    if (!report.ok()) {
      absl::FPrintF(stderr, "bench: embedded: %s\n", report.status().ToString());
      return 0;
    }
    auto start = std::chrono::steady_clock::now();
    const double cpu0 = ProcessCpuSeconds();
    report = coordinator::RunJobClient((*cluster)->channel(), *dataset, nullptr, client);
    const double s = Seconds(start);
    embedded_cpu_per_wall = (ProcessCpuSeconds() - cpu0) / s;
    if (!report.ok()) {
      absl::FPrintF(stderr, "bench: embedded: %s\n", report.status().ToString());
      return 0;
    }
    buckets = layout::BucketByCrowding(report->records);
    int64_t engine_us = 0;
    for (const auto& r : report->records) engine_us += r.stats.total_us;
    embedded_engine_ms_per_room = engine_us * 1e-3 / rooms.size();
    return rooms.size() / s;
  };
  // Alternating rounds: a round's two runs are back to back, so the machine's other load hits both
  // alike. Figures are medians over the rounds, the ratio the median of the rounds' ratios. A
  // first, untimed round warms the process (the allocator's heaps, gRPC's and TBB's threads), as a
  // running cluster is warm.
  const double warm_engine = engine_alone();
  const double warm_embedded = embedded();
  if (warm_embedded == 0) return 1;
  absl::FPrintF(text,
                "warm-up round, not counted (rooms/s): engine alone %.0f, embedded cluster %.0f\n",
                warm_engine, warm_embedded);
  std::vector<double> engine_runs, embedded_runs, ratios;
  for (int round = 0; round < flags.rounds; ++round) {
    engine_runs.push_back(engine_alone());
    embedded_runs.push_back(embedded());
    if (embedded_runs.back() == 0) return 1;
    ratios.push_back(embedded_runs.back() / engine_runs.back());
  }
  const double engine_median = Median(engine_runs);
  const double embedded_median = Median(embedded_runs);
  const double embedded_ratio = Median(ratios);
  absl::FPrintF(text, "rounds (rooms/s, engine alone / embedded cluster = ratio):");
  for (size_t r = 0; r < ratios.size(); ++r) {
    absl::FPrintF(text, " %.0f/%.0f=%.2f", engine_runs[r], embedded_runs[r], ratios[r]);
  }
  absl::FPrintF(text, "\n");
  absl::FPrintF(
      text, "busy cores (CPU s per wall s, last round): engine alone %.2f, embedded cluster %.2f\n",
      engine_cpu_per_wall, embedded_cpu_per_wall);
  absl::FPrintF(
      text,
      "engine time per room (mean, last round): engine alone %.3f ms, in the embedded cluster "
      "%.3f ms\n",
      engine_ms_per_room, embedded_engine_ms_per_room);
  std::vector<Figure> figures;
  figures.push_back({absl::StrFormat("engine alone (%d threads)", cores), engine_median,
                     rooms.size() / engine_median});
  figures.push_back({absl::StrFormat("embedded cluster (%d workers)", embedded_workers),
                     embedded_median, rooms.size() / embedded_median});

  // 3. The coordinator's dispatch rate: no-op tasks to in-process workers.
  double dispatch_per_s = 0;
  {
    coordinator::CoordinatorOptions options;
    options.listen = "";
    absl::StatusOr<std::unique_ptr<coordinator::Coordinator>> started =
        coordinator::Coordinator::Start(options);
    if (!started.ok() || !(*started)->WaitRecovered().ok()) {
      absl::FPrintF(stderr, "bench: the coordinator did not start\n");
      return 1;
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
    auto start = std::chrono::steady_clock::now();
    c->WithScheduler([&](coordinator::Scheduler& s) { s.AddNoopTasks(flags.noop_tasks); });
    int64_t done = 0;
    while (done < flags.noop_tasks && Seconds(start) < 60) {
      absl::SleepFor(absl::Milliseconds(5));
      c->WithScheduler([&](coordinator::Scheduler& s) { done = s.noop_completed(); });
    }
    const double s = Seconds(start);
    dispatch_per_s = done / s;
    for (auto& w : workers) w->Stop();
    c->Shutdown();
  }

  // 4. Multi-process clusters on loopback: the store goes to the coordinator process.
  std::vector<std::string> cold_jobs;  // the first job of each, as "<n> workers <seconds>"
  double plain_rooms_per_s = 0, secure_rooms_per_s = 0;  // the 2-worker clusters
  prior_store.reset();
  if (!flags.skip_processes) {
    struct ProcessCluster {
      int workers;
      bool secure;
    };
    std::vector<ProcessCluster> clusters = {{1, false}, {2, false}};
    if (!flags.tls_dir.empty()) clusters.push_back({2, true});
    for (const auto& [n, secure] : clusters) {
      const std::string name = absl::StrCat(n, secure ? "-secure" : "");
      const std::string port_file = absl::StrCat(dir, "/port-", name);
      const std::string& t = flags.tls_dir;
      std::vector<std::string> coordinator_args = {
          "coordinator", "--listen", "127.0.0.1:0", "--store", store_dir, "--port-file", port_file};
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
          absl::FPrintF(stderr, "bench: --tls-dir: %s\n", token.status().ToString());
          return 1;
        }
        client_transport.token = *token;
      }
      const std::unique_ptr<process::ChildProcess> coordinator =
          StartSelf(coordinator_args, absl::StrCat(dir, "/coordinator-", name, ".log"));
      const int port = process::WaitForPortFile(port_file);
      if (port == 0) {
        absl::FPrintF(stderr, "bench: the coordinator did not start (see %s/coordinator-%d.log)\n",
                      dir, n);
        return 1;
      }
      std::vector<std::unique_ptr<process::ChildProcess>> workers;
      workers.reserve(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        std::vector<std::string> worker_args = {"worker", "--coordinator",
                                                absl::StrCat("127.0.0.1:", port), "--slots", "1"};
        worker_args.insert(worker_args.end(), worker_tls.begin(), worker_tls.end());
        workers.push_back(
            StartSelf(std::move(worker_args), absl::StrCat(dir, "/worker-", name, "-", i, ".log")));
      }
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(64 << 20);
      args.SetMaxSendMessageSize(64 << 20);
      absl::StatusOr<std::shared_ptr<grpc::Channel>> made =
          rpc::MakeChannel(absl::StrCat("127.0.0.1:", port), client_transport, args);
      if (!made.ok()) {
        absl::FPrintF(stderr, "bench: %s\n", made.status().ToString());
        return 1;
      }
      std::shared_ptr<grpc::Channel> channel = *made;
      // A first job finds the workers connecting and their caches cold; the second, timed like the
      // embedded cluster's, is the steady state.
      coordinator::JobClientOptions client;
      client.job.set_seed(seed);
      double first_s = 0, s = 0;
      for (double* seconds : {&first_s, &s}) {
        auto start = std::chrono::steady_clock::now();
        absl::StatusOr<coordinator::JobClientReport> report =
            coordinator::RunJobClient(channel, *dataset, nullptr, client);
        *seconds = Seconds(start);
        if (!report.ok()) {
          absl::FPrintF(stderr, "bench: %d-worker cluster: %s\n", n, report.status().ToString());
          return 1;
        }
      }
      figures.push_back({absl::StrFormat("loopback cluster, %d worker%s x 1 slot%s", n,
                                         n > 1 ? "s" : "", secure ? ", TLS+mTLS+tokens" : ""),
                         rooms.size() / s, s});
      cold_jobs.push_back(absl::StrFormat("%d worker%s%s %.3f s", n, n > 1 ? "s" : "",
                                          secure ? " secured" : "", first_s));
      if (n == 2) (secure ? secure_rooms_per_s : plain_rooms_per_s) = rooms.size() / s;
    }
  }

  const double base = figures[0].rooms_per_s;
  absl::FPrintF(text, "\n%-52s %12s %10s %10s\n", "configuration (medians)", "rooms/s", "seconds",
                "ratio");
  for (size_t i = 0; i < figures.size(); ++i) {
    const Figure& f = figures[i];
    absl::FPrintF(text, "%-52s %12.1f %10.3f %10.2f\n", f.name, f.rooms_per_s, f.seconds,
                  i == 1 ? embedded_ratio : f.rooms_per_s / base);
  }
  if (!cold_jobs.empty()) {
    absl::FPrintF(text, "loopback first jobs (workers connecting, caches cold): %s\n",
                  absl::StrJoin(cold_jobs, ", "));
  }
  if (secure_rooms_per_s > 0 && plain_rooms_per_s > 0) {
    absl::FPrintF(text, "secured / plaintext 2-worker cluster: %.2f (budget >= 0.90: %s)\n",
                  secure_rooms_per_s / plain_rooms_per_s,
                  secure_rooms_per_s >= 0.9 * plain_rooms_per_s ? "PASS" : "FAIL");
  }
  absl::FPrintF(
      text, "\ncoordinator dispatch, no-op tasks: %.0f tasks/s (%d tasks, %d in-process workers)\n",
      dispatch_per_s, flags.noop_tasks, cores);
  absl::FPrintF(text, "\nlatency by crowding degree (embedded cluster, engine time per room):\n%s",
                layout::CrowdingTable(buckets));
  absl::FPrintF(
      text,
      "\nbudgets: embedded cluster >= 0.80 x engine: %.2f %s; dispatch >= 20000 tasks/s: %.0f %s\n",
      embedded_ratio, embedded_ratio >= 0.8 ? "PASS" : "FAIL", dispatch_per_s,
      dispatch_per_s >= 20000 ? "PASS" : "FAIL");
  if (flags.json) {
    BenchJson json;
    json.rooms = static_cast<int>(rooms.size());
    json.cores = cores;
    json.figures = figures;
    json.embedded_ratio = embedded_ratio;
    json.dispatch_per_s = dispatch_per_s;
    json.secured_ratio = secure_rooms_per_s > 0 && plain_rooms_per_s > 0
                             ? secure_rooms_per_s / plain_rooms_per_s
                             : 0;
    json.cold_jobs = cold_jobs;
    json.buckets = buckets;
    absl::PrintF("%s\n", WriteBenchJson(json));
  }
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
  sub->callback([flags, &exit_code] {
    exit_code = flags->scale > 0 ? RunScaleBench(flags->scale, flags->dir) : RunBench(*flags);
  });
});

}  // namespace
}  // namespace hl::cli
