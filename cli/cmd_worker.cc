// `hyperlayout worker`: runs tasks of a coordinator until SIGINT/SIGTERM.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "cli/transport_flags.h"
#include "process/signals.h"
#include "rpc/health_server.h"
#include "spdlog/spdlog.h"
#include "worker/cpu_budget.h"
#include "worker/worker.h"

namespace hl::cli {
namespace {

struct WorkerFlags {
  std::string coordinator = "127.0.0.1:7070";
  int slots = 0;
  int prefetch = -1;
  int cache_mb = 256;
  std::string id;
  TransportFlags transport;
  HealthFlags health;
};

int RunWorker(const WorkerFlags& flags) {
  process::BlockTerminationSignals();
  worker::WorkerOptions options;
  options.coordinator = flags.coordinator;
  absl::StatusOr<rpc::TransportOptions> transport = ClientTransport(flags.transport);
  // The files are checked now: a typo is an error at start, not a reconnect loop.
  const absl::Status usable = transport.ok()
                                  ? rpc::MakeChannel(flags.coordinator, *transport).status()
                                  : transport.status();
  if (!usable.ok()) {
    absl::FPrintF(stderr, "worker: %s\n", usable.ToString());
    return 1;
  }
  options.transport = *std::move(transport);
  if (flags.slots > 0) {
    options.slots = flags.slots;
    spdlog::info("worker: slots {} (--slots)", options.slots);
  } else {
    const worker::CpuBudget budget = worker::DetectCpuBudget();
    options.slots = budget.cpus;
    spdlog::info("worker: slots {} ({})", options.slots, budget.reason);
  }
  options.prefetch = flags.prefetch;
  options.cache_bytes = static_cast<size_t>(flags.cache_mb) << 20;
  options.worker_id = flags.id;
  std::unique_ptr<rpc::HealthServer> health;
  if (!flags.health.listen.empty()) {
    absl::StatusOr<std::unique_ptr<rpc::HealthServer>> started =
        rpc::HealthServer::Start(flags.health.listen, /*serving=*/false);
    absl::Status announced = started.status();
    if (started.ok()) {
      health = *std::move(started);
      announced = process::AnnounceListening("worker health", flags.health.listen, health->port(),
                                             flags.health.port_file);
    }
    if (!announced.ok()) {
      absl::FPrintF(stderr, "worker: %s\n", announced.ToString());
      return 1;
    }
    options.on_health = [raw = health.get()](bool serving) { raw->SetServing(serving); };
  }
  worker::Worker worker(std::move(options));
  worker.Start();
  int signal = process::WaitForTerminationSignal();
  spdlog::info("worker {}: signal {}, stopping", worker.id(), signal);
  if (health) health->Shutdown();
  worker.Stop();
  return 0;
}

HL_REGISTER_COMMAND("worker", 62, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<WorkerFlags>();
  CLI::App* sub = app.add_subcommand("worker", "Run layout tasks for a coordinator");
  sub->add_option("--coordinator", flags->coordinator, "Coordinator host:port");
  sub->add_option(
         "--slots", flags->slots,
         "Tasks run at once (0: one per CPU the process may use: its affinity mask, bounded by "
         "its cgroup's CPU quota, e.g. a container's CPU limit)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--prefetch", flags->prefetch,
                  "Tasks queued beyond the slots (-1: as many as slots)");
  sub->add_option("--cache-mb", flags->cache_mb, "Prior cache bound [MiB]")
      ->check(CLI::PositiveNumber);
  sub->add_option("--id", flags->id, "Worker id in logs (default: host-pid)");
  AddClientTransportFlags(sub, &flags->transport);
  AddHealthFlags(sub, &flags->health,
                 "SERVING while the stream to the coordinator is up and the prior store answers");
  sub->callback([flags, &exit_code] { exit_code = RunWorker(*flags); });
});

}  // namespace
}  // namespace hl::cli
