#include "worker/worker.h"

#include <unistd.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "codec/codec.h"
#include "spdlog/spdlog.h"
#include "worker/cpu_budget.h"
#include "worker/credit_window.h"

namespace hl::worker {
namespace {

int DefaultSlots(int slots) { return slots > 0 ? slots : DetectCpuBudget().cpus; }

std::string DefaultId(const std::string& id) {
  if (!id.empty()) return id;
  static std::atomic<int> counter{0};
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  return absl::StrCat(host, "-", getpid(), "-", counter++);
}

// What one connection shares between its reader, its writer and the task callbacks. Results and
// credits queue in the outbox; the writer sends everything queued as one message, with a heartbeat
// when one is due.
struct ConnectionState {
  ConnectionState(int slots, int prefetch) : window(slots, prefetch) {}
  hl::base::Mutex mu;
  bool alive ABSL_GUARDED_BY(mu) = true;
  CreditWindow window ABSL_GUARDED_BY(mu);
  std::vector<v1::TaskResult> outbox ABSL_GUARDED_BY(mu);
  int credits ABSL_GUARDED_BY(mu) = 0;
  // The prior store is unreachable (a task stopped on an infrastructure error, or the access
  // could not be made): the credits of finished tasks are withheld, so the worker takes no tasks,
  // until the store answers again.
  bool store_down ABSL_GUARDED_BY(mu) = false;
  std::string store_down_why ABSL_GUARDED_BY(mu);  // the error that stopped the last task
  int withheld ABSL_GUARDED_BY(mu) = 0;

  bool HasOutput() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    return !alive || !outbox.empty() || credits > 0;
  }
  bool StoreDownOrDead() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) { return !alive || store_down; }
  bool Dead() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) { return !alive; }
  // A task left the worker: its result and its credit go up with the next message (the credit
  // later, when the store is down).
  void Finish(v1::TaskResult result) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    if (result.infrastructure()) {
      store_down = true;
      store_down_why = result.error().message();
    }
    outbox.push_back(std::move(result));
    if (store_down) {
      withheld += window.Release();
    } else {
      credits += window.Release();
    }
  }
};

}  // namespace

Worker::Worker(WorkerOptions options)
    : options_(std::move(options)),
      id_(DefaultId(options_.worker_id)),
      runner_(DefaultSlots(options_.slots), options_.hyper) {
  if (options_.prefetch < 0) options_.prefetch = runner_.slots();
  if (!options_.prior_access) options_.prior_access = RemotePriorAccess(options_.cache_bytes);
}

Worker::~Worker() { Stop(); }

void Worker::Start() {
  thread_ = std::thread([this] { Run(); });
}

void Worker::Stop() {
  if (!stop_.HasBeenNotified()) stop_.Notify();
  {
    hl::base::MutexLock lock(&context_mu_);
    if (grpc::ClientContext* ctx = context_.load()) ctx->TryCancel();
  }
  if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
  runner_.Drain();
}

void Worker::Run() {
  absl::Duration backoff = options_.backoff_initial;
  while (!stop_.HasBeenNotified()) {
    const int64_t before = tasks_done_.load();
    const absl::Time started = absl::Now();
    ServeConnection();
    if (stop_.HasBeenNotified()) break;
    // A connection that did work (or lasted) resets the backoff; failures in a row double it.
    if (tasks_done_.load() > before || absl::Now() - started > absl::Seconds(5)) {
      backoff = options_.backoff_initial;
    } else {
      backoff = std::min(backoff * 2, options_.backoff_max);
    }
    stop_.WaitForNotificationWithTimeout(backoff);
  }
}

void Worker::ReportHealth(bool serving) {
  hl::base::MutexLock lock(&health_mu_);
  if (serving == serving_) return;
  serving_ = serving;
  if (options_.on_health) options_.on_health(serving);
}

void Worker::ServeConnection() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  std::shared_ptr<grpc::Channel> channel;
  if (options_.channel_factory) {
    channel = options_.channel_factory();
  } else {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> made =
        rpc::MakeChannel(options_.coordinator, options_.transport, args);
    if (!made.ok()) {
      spdlog::error("worker {}: {}", id_, made.status().ToString());
      return;
    }
    channel = *std::move(made);
  }
  if (!channel) return;
  auto stub = v1::WorkerService::NewStub(channel);
  grpc::ClientContext context;
  {
    hl::base::MutexLock lock(&context_mu_);
    if (stop_.HasBeenNotified()) return;
    context_.store(&context);
  }
  auto stream = stub->Connect(&context);
  auto state = std::make_shared<ConnectionState>(runner_.slots(), options_.prefetch);
  v1::WorkerMessage hello;
  hello.mutable_hello()->set_worker_id(id_);
  hello.mutable_hello()->set_slots(runner_.slots());
  hello.mutable_hello()->set_prefetch(options_.prefetch);
  hello.mutable_hello()->set_build("hyperlayout 0.1.0");
  {
    hl::base::MutexLock lock(&state->mu);
    hello.set_credits(state->window.Reset());
  }
  const bool hello_ok = stream->Write(hello);
  std::shared_ptr<PriorAccess> access;
  std::shared_ptr<grpc::Channel> store_channel;  // set by the welcome, read by the prober
  std::atomic<int64_t> heartbeat_ms{250};
  std::thread writer, prober;
  if (hello_ok) {
    // While the store is down: ask it again with exponential backoff and jitter (re-making the
    // access when there is none); when it answers, the withheld credits go up.
    prober = std::thread([&, state] {
      std::minstd_rand random(std::random_device{}());
      while (true) {
        std::shared_ptr<grpc::Channel> channel_now;
        std::string why;
        {
          hl::base::MutexLock lock(&state->mu);
          state->mu.Await(absl::Condition(state.get(), &ConnectionState::StoreDownOrDead));
          if (!state->alive) return;
          channel_now = store_channel;
          why = std::exchange(state->store_down_why, "");
        }
        ReportHealth(false);
        spdlog::warn("worker {}: prior store unreachable{}{}: taking no tasks until it answers",
                     id_, why.empty() ? "" : ": ", why);
        absl::Duration backoff = options_.backoff_initial;
        absl::Status status;
        while (true) {
          std::uniform_real_distribution<double> jitter(0.5, 1.0);
          {
            hl::base::MutexLock lock(&state->mu);
            if (state->mu.AwaitWithTimeout(absl::Condition(state.get(), &ConnectionState::Dead),
                                           backoff * jitter(random))) {
              return;
            }
            channel_now = store_channel;
          }
          backoff = std::min(backoff * 2, options_.backoff_max);
          std::shared_ptr<PriorAccess> a = std::atomic_load(&access);
          if (a) {
            status = a->Ping();
          } else if (channel_now) {
            absl::StatusOr<std::unique_ptr<PriorAccess>> made = options_.prior_access(channel_now);
            status = made.status();
            if (made.ok())
              std::atomic_store(&access, std::shared_ptr<PriorAccess>(*std::move(made)));
          } else {
            continue;
          }
          if (status.ok()) break;
          spdlog::warn("worker {}: prior store still unreachable: {}", id_,
                       std::string(status.message()));
        }
        hl::base::MutexLock lock(&state->mu);
        spdlog::info("worker {}: prior store answers again: taking tasks ({} credits)", id_,
                     state->withheld);
        state->store_down = false;
        state->credits += state->withheld;
        state->withheld = 0;
        ReportHealth(true);
      }
    });
    writer = std::thread([&, state] {
      absl::Time last_heartbeat = absl::Now();
      while (true) {
        v1::WorkerMessage message;
        {
          hl::base::MutexLock lock(&state->mu);
          state->mu.AwaitWithTimeout(absl::Condition(state.get(), &ConnectionState::HasOutput),
                                     absl::Milliseconds(heartbeat_ms.load()));
          if (!state->alive) return;
          for (auto& r : state->outbox) *message.add_results() = std::move(r);
          state->outbox.clear();
          message.set_credits(state->credits);
          state->credits = 0;
        }
        if (absl::Now() - last_heartbeat >= absl::Milliseconds(heartbeat_ms.load())) {
          last_heartbeat = absl::Now();
          auto* hb = message.mutable_heartbeat();
          hb->set_running(runner_.running());
          hb->set_queued(runner_.pending() - runner_.running());
          if (std::shared_ptr<PriorAccess> a = std::atomic_load(&access))
            *hb->mutable_cache() = a->counters();
        }
        if (message.results_size() == 0 && message.credits() == 0 && !message.has_heartbeat())
          continue;
        // Only this thread writes after the hello, so the write needs no lock.
        if (!stream->Write(message)) return;
      }
    });
    v1::CoordinatorMessage message;
    while (stream->Read(&message)) {
      if (message.has_welcome()) {
        ++connections_;
        const auto& welcome = message.welcome();
        if (welcome.heartbeat_interval_ms() > 0) heartbeat_ms = welcome.heartbeat_interval_ms();
        grpc::ChannelArguments store_args = args;
        // A restarted store is found again within a second or two.
        store_args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 2000);
        std::shared_ptr<grpc::Channel> new_store_channel = channel;
        if (!welcome.store_address().empty()) {
          absl::StatusOr<std::shared_ptr<grpc::Channel>> made =
              rpc::MakeChannel(welcome.store_address(), options_.transport, store_args);
          if (made.ok()) {
            new_store_channel = *std::move(made);
          } else {
            spdlog::error("worker {}: store {}: {}", id_, welcome.store_address(),
                          made.status().ToString());
          }
        }
        {
          hl::base::MutexLock lock(&state->mu);
          store_channel = new_store_channel;
        }
        absl::StatusOr<std::unique_ptr<PriorAccess>> made =
            options_.prior_access(new_store_channel);
        if (!made.ok()) {
          // Tasks that come meanwhile are returned as infrastructure failures (no access), their
          // credits withheld; the prober makes the access when the store answers.
          spdlog::error("worker {}: prior store: {}; taking no tasks until it answers", id_,
                        std::string(made.status().message()));
          hl::base::MutexLock lock(&state->mu);
          state->store_down = true;
        } else {
          std::atomic_store(&access, std::shared_ptr<PriorAccess>(*std::move(made)));
          spdlog::info("worker {}: connected to {} (prior version {})", id_, options_.coordinator,
                       welcome.prior_version());
          // Under the lock: a task failing on the store meanwhile reports false after this.
          hl::base::MutexLock lock(&state->mu);
          if (!state->store_down) ReportHealth(true);
        }
      }
      for (const auto& cancel : message.cancels()) runner_.Cancel(cancel.task_id());
      for (auto& task : *message.mutable_tasks()) {
        hl::base::MutexLock lock(&state->mu);
        if (!state->window.Accept()) {
          // More tasks than credits: refuse this one at once (no credit); the coordinator re-queues
          // it.
          v1::TaskResult refusal;
          refusal.set_task_id(task.task_id());
          codec::StatusToErrorInfo(
              absl::ResourceExhaustedError("worker: task beyond the credits granted"),
              refusal.mutable_error());
          state->outbox.push_back(std::move(refusal));
          continue;
        }
        if (task.has_noop()) {  // needs no slot: answered here
          ++tasks_done_;
          v1::TaskResult done;
          done.set_task_id(task.task_id());
          state->Finish(std::move(done));
          continue;
        }
        runner_.Submit(std::move(task), std::atomic_load(&access),
                       [this, state](v1::TaskResult result) {
                         ++tasks_done_;
                         hl::base::MutexLock finish_lock(&state->mu);
                         state->Finish(std::move(result));
                       });
      }
    }
  }
  {
    hl::base::MutexLock lock(&state->mu);
    state->alive = false;
  }
  if (writer.joinable()) writer.join();
  if (prober.joinable()) prober.join();
  ReportHealth(false);
  if (std::shared_ptr<PriorAccess> a = std::atomic_load(&access)) {
    const v1::CacheCounters cache = a->counters();
    const int64_t lookups = cache.hits() + cache.misses();
    spdlog::info("worker {}: prior cache: {} hits, {} misses ({:.1f}% hits), {} bytes", id_,
                 cache.hits(), cache.misses(),
                 lookups > 0
                     ? 100.0 * static_cast<double>(cache.hits()) / static_cast<double>(lookups)
                     : 0.0,
                 cache.bytes());
  }
  grpc::Status status = stream->Finish();
  {
    hl::base::MutexLock lock(&context_mu_);
    context_.store(nullptr);
  }
  if (!stop_.HasBeenNotified()) {
    spdlog::warn("worker {}: stream to {} ended: {}", id_, options_.coordinator,
                 status.error_message());
  }
}

}  // namespace hl::worker
