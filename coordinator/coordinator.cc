#include "coordinator/coordinator.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "codec/codec.h"
#include "core/formats/sk_format.h"
#include "rpc/reflection.h"
#include "rpc/server_limits.h"
#include "spdlog/spdlog.h"

namespace hl::coordinator {

absl::StatusOr<std::string> RenderSkRoom(const std::string& sk_json,
                                         const hyperlayout::v1::RoomLayout& layout) {
  scene::RoomLayout core = codec::RoomLayoutFromProto(layout);
  // The submitted id may rename the room (NormalizeRoom): match objects, not the JSON's own id.
  core.room_id.clear();
  return formats::WriteSkRoom(sk_json, core);
}

Coordinator::Coordinator(CoordinatorOptions options) : options_(std::move(options)) {}

absl::StatusOr<std::unique_ptr<Coordinator>> Coordinator::Start(CoordinatorOptions options) {
  std::unique_ptr<Coordinator> c(new Coordinator(std::move(options)));
  if (c->options_.state_dir.empty()) {
    c->journal_ = NewMemoryJournal();
  } else {
    absl::StatusOr<std::unique_ptr<Journal>> journal = OpenRocksDbJournal(c->options_.state_dir);
    if (!journal.ok()) return journal.status();
    c->journal_ = *std::move(journal);
  }
  c->scheduler_ = std::make_unique<Scheduler>(c->options_.scheduler, &c->clock_, c->journal_.get(),
                                              &RenderSkRoom);
  c->scheduler_->set_prior_version(c->options_.prior_version);
  if (!c->options_.transport) {
    absl::StatusOr<rpc::ServerTransport> plain =
        rpc::MakeServerTransport({}, c->options_.listen.empty() ? "127.0.0.1" : c->options_.listen);
    if (!plain.ok()) return plain.status();
    c->options_.transport = *std::move(plain);
  }
  const rpc::ServerTransport& transport = *c->options_.transport;
  c->executor_ = std::make_unique<SerialExecutor>();
  c->layout_service_ = std::make_unique<LayoutServiceImpl>(c->scheduler_.get(), c->executor_.get(),
                                                           c->options_.service, transport.auth);
  c->worker_service_ =
      std::make_unique<WorkerServiceImpl>(c->scheduler_.get(), c->executor_.get(), transport.auth);
  c->layout_service_->set_recovered(&c->recovered_);
  c->worker_service_->set_recovered(&c->recovered_);

  grpc::ServerBuilder builder;
  rpc::AddReflection(builder);
  c->health_service_.SetServingStatus(false);  // from the first call: SERVING once recovered
  rpc::ServeHealth(builder, &c->health_service_);
  if (!c->options_.listen.empty()) {
    builder.AddListeningPort(c->options_.listen, transport.credentials, &c->port_);
  }
  rpc::ServerLimits limits;
  limits.max_threads = c->options_.max_threads;
  limits.max_message_bytes = c->options_.max_message_bytes;
  rpc::ApplyServerLimits(builder, "coordinator", limits);
  // One idle poller: each is woken by every event of the server, and the long-lived streams
  // (one per worker and per event stream) hold threads of their own anyway. With four, the idle
  // pollers' wake-ups cost a sixth of the coordinator's CPU in a 200,000-room job.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 1);
  builder.RegisterService(c->layout_service_.get());
  builder.RegisterService(c->worker_service_.get());
  for (grpc::Service* s : c->options_.extra_services) builder.RegisterService(s);
  c->server_ = builder.BuildAndStart();
  if (!c->server_) {
    return absl::UnavailableError(
        absl::StrCat("coordinator: cannot listen on '", c->options_.listen, "'"));
  }
  if (!c->options_.listen.empty() && c->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("coordinator: cannot bind '", c->options_.listen, "'"));
  }
  if (!c->options_.health_listen.empty()) {
    absl::StatusOr<std::unique_ptr<rpc::HealthServer>> health =
        rpc::HealthServer::Start(c->options_.health_listen, /*serving=*/false);
    if (!health.ok()) return health.status();
    c->health_ = *std::move(health);
  }
  c->executor_->Post([raw = c.get()] { raw->Recover(); });
  c->timer_ = std::thread([raw = c.get()] { raw->TimerLoop(); });
  return c;
}

void Coordinator::Recover() {
  const absl::Time start = absl::Now();
  recovery_ = scheduler_->Recover();
  if (recovery_.ok()) {
    recovered_.store(true, std::memory_order_release);
    const bool serving = !scheduler_->journal_failed();
    health_service_.SetServingStatus(serving);
    if (health_) health_->SetServing(serving);
    if (!options_.state_dir.empty()) {
      spdlog::info("coordinator: journal recovered in {:.2f} s; serving",
                   absl::ToDoubleSeconds(absl::Now() - start));
    }
  } else {
    spdlog::error("coordinator: {}", recovery_.ToString());
  }
  recovery_done_.Notify();
}

absl::Status Coordinator::WaitRecovered() {
  recovery_done_.WaitForNotification();
  return recovery_;
}

Coordinator::~Coordinator() { Shutdown(); }

std::shared_ptr<grpc::Channel> Coordinator::InProcessChannel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  return server_->InProcessChannel(args);
}

void Coordinator::WithScheduler(const std::function<void(Scheduler&)>& fn) {
  executor_->RunSync([&] { fn(*scheduler_); });
}

void Coordinator::TimerLoop() {
  absl::Time next_live = SteadyNow() + absl::Seconds(1);
  bool serving = true;
  while (!stop_.WaitForNotificationWithTimeout(options_.tick)) {
    executor_->Post([this] { scheduler_->Tick(); });
    layout_service_->CancelIdleSubmissions();
    // Recover() sets health once the journal is read; from then on it follows the journal:
    // NOT_SERVING while it cannot be written.
    if (!recovered_.load(std::memory_order_acquire)) continue;
    if (const bool writable = !scheduler_->journal_failed(); writable != serving) {
      serving = writable;
      health_service_.SetServingStatus(serving);
      if (health_) health_->SetServing(serving);
    }
    if (SteadyNow() >= next_live) {
      next_live = SteadyNow() + absl::Seconds(1);
      executor_->Post([this] { scheduler_->PublishLive(); });
    }
  }
}

void Coordinator::Shutdown() {
  if (!stop_.HasBeenNotified()) stop_.Notify();
  if (timer_.joinable()) timer_.join();
  // Probes see NOT_SERVING while the server stops; open health watches end.
  health_service_.Shutdown();
  if (health_) health_->Shutdown();
  if (server_) {
    server_->Shutdown(absl::ToChronoTime(absl::Now() + absl::Milliseconds(500)));
  }
  if (executor_) executor_->Shutdown();
}

void Coordinator::Wait() { stop_.WaitForNotification(); }

}  // namespace hl::coordinator
