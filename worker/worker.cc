#include "worker/worker.h"

#include <unistd.h>

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"
#include "worker/codec.h"
#include "worker/credit_window.h"

namespace hl::worker {
namespace {

int DefaultSlots(int slots) {
  if (slots > 0) return slots;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

std::string DefaultId(const std::string& id) {
  if (!id.empty()) return id;
  static std::atomic<int> counter{0};
  char host[256] = {};
  gethostname(host, sizeof(host) - 1);
  return absl::StrCat(host, "-", getpid(), "-", counter++);
}

// What one connection shares between its reader, its heartbeat thread and the task callbacks.
struct SessionState {
  SessionState(int slots, int prefetch) : window(slots, prefetch) {}
  absl::Mutex mu;
  grpc::ClientReaderWriter<v1::WorkerMessage, v1::CoordinatorMessage>* stream ABSL_GUARDED_BY(mu) = nullptr;
  bool alive ABSL_GUARDED_BY(mu) = true;
  CreditWindow window ABSL_GUARDED_BY(mu);

  // Writes `message` unless the stream has ended. False when the write failed.
  bool Write(const v1::WorkerMessage& message) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) {
    if (!alive || !stream) return false;
    return stream->Write(message);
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
    absl::MutexLock lock(&context_mu_);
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
    Session();
    if (stop_.HasBeenNotified()) break;
    // A session that did work (or lasted) resets the backoff; failures in a row double it.
    if (tasks_done_.load() > before || absl::Now() - started > absl::Seconds(5)) {
      backoff = options_.backoff_initial;
    } else {
      backoff = std::min(backoff * 2, options_.backoff_max);
    }
    stop_.WaitForNotificationWithTimeout(backoff);
  }
}

void Worker::Session() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  std::shared_ptr<grpc::Channel> channel =
      options_.channel_factory
          ? options_.channel_factory()
          : grpc::CreateCustomChannel(options_.coordinator, grpc::InsecureChannelCredentials(), args);
  if (!channel) return;
  auto stub = v1::WorkerService::NewStub(channel);
  grpc::ClientContext context;
  {
    absl::MutexLock lock(&context_mu_);
    if (stop_.HasBeenNotified()) return;
    context_.store(&context);
  }
  auto stream = stub->Connect(&context);
  auto state = std::make_shared<SessionState>(runner_.slots(), options_.prefetch);
  bool hello_ok;
  {
    absl::MutexLock lock(&state->mu);
    state->stream = stream.get();
    v1::WorkerMessage hello;
    hello.mutable_hello()->set_worker_id(id_);
    hello.mutable_hello()->set_slots(runner_.slots());
    hello.mutable_hello()->set_prefetch(options_.prefetch);
    hello.mutable_hello()->set_build("hyperlayout 0.1.0");
    hello.set_credits(state->window.Reset());
    hello_ok = state->Write(hello);
  }
  std::shared_ptr<PriorAccess> access;
  std::atomic<int64_t> heartbeat_ms{250};
  absl::Notification session_over;
  std::thread heartbeat;
  if (hello_ok) {
    heartbeat = std::thread([&, state] {
      while (!session_over.WaitForNotificationWithTimeout(absl::Milliseconds(heartbeat_ms.load()))) {
        v1::WorkerMessage message;
        auto* hb = message.mutable_heartbeat();
        hb->set_running(runner_.running());
        hb->set_queued(runner_.pending() - runner_.running());
        if (std::shared_ptr<PriorAccess> a = std::atomic_load(&access)) *hb->mutable_cache() = a->counters();
        absl::MutexLock lock(&state->mu);
        if (!state->Write(message)) break;
      }
    });
    v1::CoordinatorMessage message;
    while (stream->Read(&message)) {
      if (message.has_welcome()) {
        ++sessions_;
        const auto& welcome = message.welcome();
        if (welcome.heartbeat_interval_ms() > 0) heartbeat_ms = welcome.heartbeat_interval_ms();
        std::shared_ptr<grpc::Channel> store_channel =
            welcome.store_address().empty()
                ? channel
                : grpc::CreateCustomChannel(welcome.store_address(), grpc::InsecureChannelCredentials(), args);
        absl::StatusOr<std::unique_ptr<PriorAccess>> made = options_.prior_access(store_channel);
        if (!made.ok()) {
          spdlog::error("worker {}: prior store: {}", id_, std::string(made.status().message()));
          context.TryCancel();
          continue;
        }
        std::atomic_store(&access, std::shared_ptr<PriorAccess>(*std::move(made)));
        spdlog::info("worker {}: connected to {} (prior version {})", id_, options_.coordinator,
                     welcome.prior_version());
      }
      for (const auto& cancel : message.cancels()) runner_.Cancel(cancel.task_id());
      for (auto& task : *message.mutable_tasks()) {
        bool accepted;
        {
          absl::MutexLock lock(&state->mu);
          accepted = state->window.Accept();
          if (!accepted) {
            // More tasks than credits: refuse this one at once; the coordinator re-queues it.
            v1::WorkerMessage refusal;
            refusal.mutable_result()->set_task_id(task.task_id());
            StatusToErrorInfo(absl::ResourceExhaustedError("worker: task beyond the credits granted"),
                              refusal.mutable_result()->mutable_error());
            state->Write(refusal);
          }
        }
        if (!accepted) continue;
        runner_.Submit(std::move(task), std::atomic_load(&access), [this, state](v1::TaskResult result) {
          ++tasks_done_;
          v1::WorkerMessage out;
          *out.mutable_result() = std::move(result);
          absl::MutexLock lock(&state->mu);
          out.set_credits(state->window.Release());
          state->Write(out);
        });
      }
    }
  }
  {
    absl::MutexLock lock(&state->mu);
    state->alive = false;
    state->stream = nullptr;
  }
  session_over.Notify();
  if (heartbeat.joinable()) heartbeat.join();
  grpc::Status status = stream->Finish();
  {
    absl::MutexLock lock(&context_mu_);
    context_.store(nullptr);
  }
  if (!stop_.HasBeenNotified()) {
    spdlog::warn("worker {}: stream to {} ended: {}", id_, options_.coordinator, status.error_message());
  }
}

}  // namespace hl::worker
