// `hyperlayout coordinator` (the cluster's job manager, hosting the prior store service unless
// pointed at a standalone one) and `hyperlayout store` (a standalone prior store server).
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "cli/command.h"
#include "cli/transport_flags.h"
#include "coordinator/coordinator.h"
#include "core/base/allocator.h"
#include "process/signals.h"
#include "rpc/health_server.h"
#include "rpc/health_service.h"
#include "rpc/reflection.h"
#include "rpc/server_limits.h"
#include "rpc/status.h"
#include "rpc/transport.h"
#include "spdlog/spdlog.h"
#include "store/catalog_proxy.h"
#include "store/rocksdb_store.h"
#include "store/store_service.h"

namespace hl::cli {
namespace {

// The store server's thread bound: workers read in batches, so a few per worker slot suffice.
constexpr int kStoreServerThreads = 256;
// The free memory the coordinator's threads may cache together: it holds what is in flight, and
// an idle coordinator should hold about the same after any job (tcmalloc's 32 MB default left 15-20
// MB of free memory in the caches of its many gRPC threads, growing from job to job).
constexpr size_t kCoordinatorThreadCacheBytes = size_t{4} << 20;

struct CoordinatorFlags {
  std::string listen = "127.0.0.1:7070";
  std::string state;
  std::string store;
  std::string store_addr;
  std::string port_file;
  HealthFlags health;
  int shard_size = 16;
  int max_attempts = 3;
  double lease_s = 60;
  int heartbeat_timeout_ms = 3000;
  int heartbeat_interval_ms = 250;
  std::string retain = "168h";
  TransportFlags transport;
  std::string data_root;
  int max_room_vertices = coordinator::RoomLimits{}.max_vertices;
  int max_room_objects = coordinator::RoomLimits{}.max_objects;
  int max_rooms_per_job = coordinator::ServiceOptions{}.max_rooms_per_job;
  int64_t max_layouts_per_job = coordinator::ServiceOptions{}.max_layouts_per_job;
  int max_active_jobs = coordinator::ServiceOptions{}.max_active_jobs;
  int max_open_submissions = coordinator::ServiceOptions{}.max_open_submissions;
  int max_waiting_calls = coordinator::ServiceOptions{}.max_waiting_calls;
  double submission_idle_timeout_s =
      absl::ToDoubleSeconds(coordinator::ServiceOptions{}.submission_idle_timeout);
};

int RunCoordinator(const CoordinatorFlags& flags) {
  process::BlockTerminationSignals();
  base::LimitThreadCaches(kCoordinatorThreadCacheBytes);
  coordinator::CoordinatorOptions options;
  options.listen = flags.listen;
  options.health_listen = flags.health.listen;
  options.state_dir = flags.state;
  options.scheduler.shard_size = flags.shard_size;
  options.scheduler.max_attempts = flags.max_attempts;
  options.scheduler.lease = absl::Seconds(flags.lease_s);
  options.scheduler.heartbeat_timeout = absl::Milliseconds(flags.heartbeat_timeout_ms);
  options.scheduler.heartbeat_interval = absl::Milliseconds(flags.heartbeat_interval_ms);
  (void)absl::ParseDuration(flags.retain, &options.scheduler.retain);  // checked when parsed
  options.service.room.max_vertices = flags.max_room_vertices;
  options.service.room.max_objects = flags.max_room_objects;
  options.service.max_rooms_per_job = flags.max_rooms_per_job;
  options.service.max_layouts_per_job = flags.max_layouts_per_job;
  options.service.max_active_jobs = flags.max_active_jobs;
  options.service.max_open_submissions = flags.max_open_submissions;
  options.service.max_waiting_calls = flags.max_waiting_calls;
  options.service.submission_idle_timeout = absl::Seconds(flags.submission_idle_timeout_s);
  options.service.datasets.root = flags.data_root;
  absl::StatusOr<rpc::ServerTransport> transport =
      rpc::MakeServerTransport(flags.transport.options, flags.listen);
  if (!transport.ok()) {
    absl::FPrintF(stderr, "coordinator: %s\n", transport.status().ToString());
    return 1;
  }
  options.transport = *transport;

  std::unique_ptr<store::PriorStore> prior_store;
  std::unique_ptr<store::StoreServiceImpl> store_service;
  std::unique_ptr<store::CatalogProxyService> catalog_proxy;
  if (flags.store_addr.empty()) {
    if (flags.store.empty()) {
      absl::FPrintF(stderr,
                    "coordinator: --store DIR (embedded store) or --store-addr ADDR is required\n");
      return 1;
    }
    store::RocksDbStoreOptions store_options;
    store_options.create_if_missing = false;  // a mistyped path is an error, not an empty store
    store_options.require_published = true;   // and one with no priors, not an empty job
    absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
        store::OpenRocksDbStore(flags.store, store_options);
    if (!opened.ok()) {
      absl::FPrintF(stderr, "coordinator: %s\n", opened.status().ToString());
      return 1;
    }
    prior_store = *std::move(opened);
    store_service = std::make_unique<store::StoreServiceImpl>(prior_store.get(), transport->auth);
    options.extra_services.push_back(store_service.get());
    options.prior_version = prior_store->version();
  } else {
    // To the store, the coordinator is a client: its certificate (when the store has TLS) and
    // --token-file.
    absl::StatusOr<rpc::TransportOptions> client = ClientTransport(flags.transport);
    if (!client.ok()) {
      absl::FPrintF(stderr, "coordinator: %s\n", client.status().ToString());
      return 1;
    }
    if (client->tls_ca.empty()) client->tls_cert = client->tls_key = "";
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
        rpc::MakeChannel(flags.store_addr, *client);
    if (!channel.ok()) {
      absl::FPrintF(stderr, "coordinator: %s\n", channel.status().ToString());
      return 1;
    }
    absl::StatusOr<std::unique_ptr<store::RemotePriorSource>> remote =
        store::RemotePriorSource::Connect(*channel);
    if (!remote.ok()) {
      absl::FPrintF(stderr, "coordinator: store at %s: %s\n", flags.store_addr,
                    remote.status().ToString());
      return 1;
    }
    options.prior_version = (*remote)->version();
    options.scheduler.store_address = flags.store_addr;
    catalog_proxy = std::make_unique<store::CatalogProxyService>(*channel, transport->auth);
    options.extra_services.push_back(catalog_proxy.get());
  }
  absl::StatusOr<std::unique_ptr<coordinator::Coordinator>> started =
      coordinator::Coordinator::Start(std::move(options));
  if (!started.ok()) {
    absl::FPrintF(stderr, "coordinator: %s\n", started.status().ToString());
    return 1;
  }
  absl::Status announced =
      process::AnnounceListening("coordinator", flags.listen, (*started)->port(), flags.port_file);
  if (announced.ok() && !flags.health.listen.empty()) {
    announced = process::AnnounceListening("coordinator health", flags.health.listen,
                                           (*started)->health_port(), flags.health.port_file);
  }
  if (!announced.ok()) {
    absl::FPrintF(stderr, "coordinator: %s\n", announced.ToString());
    return 1;
  }
  // Listening (health NOT_SERVING) while the journal is read: a long history delays serving, not
  // answering. A journal that cannot be recovered stops the coordinator.
  if (absl::Status recovered = (*started)->WaitRecovered(); !recovered.ok()) {
    absl::FPrintF(stderr, "coordinator: %s\n", recovered.ToString());
    (*started)->Shutdown();
    return 1;
  }
  int signal = process::WaitForTerminationSignal();
  spdlog::info("coordinator: signal {}, shutting down", signal);
  (*started)->Shutdown();
  return 0;
}

struct StoreFlags {
  std::string listen = "127.0.0.1:7071";
  std::string store;
  std::string port_file;
  HealthFlags health;
  TransportFlags transport;
};

int RunStoreServer(const StoreFlags& flags) {
  process::BlockTerminationSignals();
  store::RocksDbStoreOptions store_options;
  store_options.create_if_missing = false;
  store_options.require_published = true;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
      store::OpenRocksDbStore(flags.store, store_options);
  if (!opened.ok()) {
    absl::FPrintF(stderr, "store: %s\n", opened.status().ToString());
    return 1;
  }
  absl::StatusOr<rpc::ServerTransport> transport =
      rpc::MakeServerTransport(flags.transport.options, flags.listen);
  if (!transport.ok()) {
    absl::FPrintF(stderr, "store: %s\n", transport.status().ToString());
    return 1;
  }
  store::StoreServiceImpl service(opened->get(), transport->auth);
  rpc::HealthService health_service;  // outlives the server
  grpc::ServerBuilder builder;
  rpc::AddReflection(builder);
  rpc::ServeHealth(builder, &health_service);
  int port = 0;
  builder.AddListeningPort(flags.listen, transport->credentials, &port);
  rpc::ServerLimits limits;
  limits.max_threads = kStoreServerThreads;
  rpc::ApplyServerLimits(builder, "store", limits);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    absl::FPrintF(stderr, "store: cannot listen on '%s'\n", flags.listen);
    return 1;
  }
  absl::Status announced = process::AnnounceListening("store", flags.listen, port, flags.port_file);
  // The store's health never changes while it serves: "" is SERVING until shutdown.
  std::unique_ptr<rpc::HealthServer> health;
  if (announced.ok() && !flags.health.listen.empty()) {
    absl::StatusOr<std::unique_ptr<rpc::HealthServer>> started =
        rpc::HealthServer::Start(flags.health.listen, /*serving=*/true);
    announced = started.status();
    if (started.ok()) {
      health = *std::move(started);
      announced = process::AnnounceListening("store health", flags.health.listen, health->port(),
                                             flags.health.port_file);
    }
  }
  if (!announced.ok()) {
    absl::FPrintF(stderr, "store: %s\n", announced.ToString());
    return 1;
  }
  process::WaitForTerminationSignal();
  if (health) health->Shutdown();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
  return 0;
}

HL_REGISTER_COMMAND("coordinator", 60, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<CoordinatorFlags>();
  CLI::App* sub = app.add_subcommand("coordinator",
                                     "Run the cluster's coordinator (jobs, workers, prior store)");
  sub->add_option("--listen", flags->listen, "host:port to serve on (port 0: chosen by the OS)");
  sub->add_option("--state", flags->state, "Journal directory (RocksDB): jobs survive a restart");
  CLI::Option* store =
      sub->add_option("--store", flags->store, "Prior store directory (RocksDB) served to workers");
  sub->add_option("--store-addr", flags->store_addr, "A standalone store server instead of --store")
      ->excludes(store);
  sub->add_option("--port-file", flags->port_file, "Write the bound port to this file");
  sub->add_option("--shard-size", flags->shard_size, "Rooms per shard task")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-attempts", flags->max_attempts, "Assignments of a room before it fails")
      ->check(CLI::PositiveNumber);
  sub->add_option("--lease-s", flags->lease_s, "Task lease [s]")->check(CLI::PositiveNumber);
  sub->add_option("--heartbeat-timeout-ms", flags->heartbeat_timeout_ms,
                  "Worker silence before re-assignment [ms]")
      ->check(CLI::PositiveNumber);
  sub->add_option("--retain", flags->retain,
                  "Keep a finished job (its events, for re-attaching) this long, then delete it "
                  "from the journal: 168h, 30m, 10s; 0 keeps every job")
      ->check(CLI::Validator(
          [](const std::string& value) {
            absl::Duration d;
            return absl::ParseDuration(value, &d) && d >= absl::ZeroDuration()
                       ? std::string()
                       : "not a duration (e.g. 168h, 30m, 10s, 0)";
          },
          "DURATION"));
  sub->add_option("--heartbeat-interval-ms", flags->heartbeat_interval_ms,
                  "Heartbeat period asked of workers [ms]")
      ->check(CLI::PositiveNumber);
  sub->add_option("--data-root", flags->data_root,
                  "Folder server-side datasets (JobOptions.dataset_path) may come from (default: "
                  "none, they are refused)");
  sub->add_option("--max-room-vertices", flags->max_room_vertices,
                  "Vertices of a room's polygon, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-room-objects", flags->max_room_objects,
                  "Objects, doors and windows of a room, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-rooms-per-job", flags->max_rooms_per_job, "Rooms of a job, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-layouts-per-job", flags->max_layouts_per_job,
                  "Room layouts (rooms x layouts_per_room) of a job, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-active-jobs", flags->max_active_jobs,
                  "Jobs receiving or running per principal, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-open-submissions", flags->max_open_submissions,
                  "Submission streams open at once per principal, at most")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-waiting-calls", flags->max_waiting_calls,
                  "StreamJobEvents streams and LayoutRoom calls open at once per principal")
      ->check(CLI::PositiveNumber);
  sub->add_option("--submission-idle-timeout-s", flags->submission_idle_timeout_s,
                  "A submission stream silent this long is cancelled [s]")
      ->check(CLI::PositiveNumber);
  AddHealthFlags(sub, &flags->health,
                 "as the main port's (NOT_SERVING while the journal cannot be written)");
  AddServerTransportFlags(sub, &flags->transport);
  AddClientTransportFlags(sub, &flags->transport, /*also_server=*/true);
  sub->callback([flags, &exit_code] { exit_code = RunCoordinator(*flags); });
});

HL_REGISTER_COMMAND("store", 61, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<StoreFlags>();
  CLI::App* sub =
      app.add_subcommand("store", "Serve a prior store to a cluster (standalone store server)");
  sub->add_option("--listen", flags->listen, "host:port to serve on (port 0: chosen by the OS)");
  sub->add_option("--store", flags->store, "Prior store directory (RocksDB)")->required();
  sub->add_option("--port-file", flags->port_file, "Write the bound port to this file");
  AddHealthFlags(sub, &flags->health, "SERVING while the store serves");
  AddServerTransportFlags(sub, &flags->transport);
  sub->callback([flags, &exit_code] { exit_code = RunStoreServer(*flags); });
});

}  // namespace
}  // namespace hl::cli
