#include <deque>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "coordinator/services.h"
#include "core/base/mutex.h"
#include "rpc/status.h"
#include "spdlog/spdlog.h"

namespace hl::coordinator {
namespace {

// The down half of one worker stream: the scheduler queues messages without blocking, a writer
// thread sends them. Thread-safe.
class StreamLink final : public WorkerLink {
 public:
  StreamLink(grpc::ServerContext* context,
             grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* stream)
      : context_(context), stream_(stream), writer_([this] { WriteLoop(); }) {}

  ~StreamLink() override { Stop(); }

  void Send(v1::CoordinatorMessage message) override {
    hl::base::MutexLock lock(&mu_);
    if (!stopped_) queue_.push_back(std::move(message));
  }

  void Close() override { context_->TryCancel(); }

  // Ends the writer thread. Called by the stream handler before it returns.
  void Stop() {
    {
      hl::base::MutexLock lock(&mu_);
      stopped_ = true;
    }
    if (writer_.joinable()) writer_.join();
  }

 private:
  bool HasWork() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return stopped_ || !queue_.empty(); }

  void WriteLoop() {
    std::deque<v1::CoordinatorMessage> batch;
    while (true) {
      {
        hl::base::MutexLock lock(&mu_);
        mu_.Await(absl::Condition(this, &StreamLink::HasWork));
        if (stopped_) return;
        batch.swap(queue_);
      }
      // Several queued dispatches travel as one message, up to kMaxWorkerMessageBytes.
      v1::CoordinatorMessage merged;
      size_t merged_bytes = 0;
      for (auto& m : batch) {
        const size_t bytes = m.ByteSizeLong();
        const bool merged_empty =
            !merged.has_welcome() && merged.tasks_size() == 0 && merged.cancels_size() == 0;
        if (!merged_empty && (m.has_welcome() || merged_bytes + bytes > kMaxWorkerMessageBytes)) {
          if (!stream_->Write(merged)) return Fail();
          merged.Clear();
          merged_bytes = 0;
        }
        merged_bytes += bytes;
        if (m.has_welcome()) *merged.mutable_welcome() = m.welcome();
        for (auto& t : *m.mutable_tasks()) *merged.add_tasks() = std::move(t);
        for (auto& c : *m.mutable_cancels()) *merged.add_cancels() = std::move(c);
      }
      batch.clear();
      if (!stream_->Write(merged)) return Fail();
    }
  }

  void Fail() { context_->TryCancel(); }

  grpc::ServerContext* const context_;
  grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* const stream_;
  hl::base::Mutex mu_;
  std::deque<v1::CoordinatorMessage> queue_ ABSL_GUARDED_BY(mu_);
  bool stopped_ ABSL_GUARDED_BY(mu_) = false;
  std::thread writer_;
};

// A worker stream's messages posted to the executor and not yet handled. The stream reads no
// further message while kMaxPending are, so a worker that sends faster than the scheduler handles
// is held back by gRPC's flow control instead of queueing closures (each with its message) without
// bound. Thread-safe.
class PendingMessages {
 public:
  static constexpr int kMaxPending = 16;

  // Waits for a place; false when `context` was cancelled meanwhile.
  bool Acquire(const grpc::ServerContext& context) {
    hl::base::MutexLock lock(&mu_);
    while (!mu_.AwaitWithTimeout(absl::Condition(this, &PendingMessages::HasRoom),
                                 absl::Milliseconds(100))) {
      if (context.IsCancelled()) return false;
    }
    ++pending_;
    return true;
  }

  void Release() {
    hl::base::MutexLock lock(&mu_);
    --pending_;
  }

 private:
  bool HasRoom() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return pending_ < kMaxPending; }

  hl::base::Mutex mu_;
  int pending_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

grpc::Status WorkerServiceImpl::Connect(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* stream) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal =
      auth_->Authorize(*context, rpc::kWorkerStream, /*needs_certificate=*/true);
  if (!principal.ok()) return rpc::ToGrpcStatus(principal.status());
  v1::WorkerMessage message;
  if (!stream->Read(&message)) return grpc::Status(grpc::StatusCode::CANCELLED, "no hello");
  constexpr int kMaxSlots = 4096;
  if (!message.has_hello() || message.hello().slots() <= 0 || message.hello().slots() > kMaxSlots ||
      message.hello().prefetch() > kMaxSlots) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        absl::StrCat("worker stream: the first message must be a hello with slots "
                                     "and prefetch in (0, ",
                                     kMaxSlots, "]"));
  }
  const WorkerId id = next_id_++;
  auto link = std::make_shared<StreamLink>(context, stream);
  spdlog::info("coordinator: worker {} ({}) connected ({} slots, {} prefetch)",
               message.hello().worker_id(), principal->name, message.hello().slots(),
               message.hello().prefetch());
  executor_->Post([this, id, hello = message.hello(), credits = message.credits(), link] {
    scheduler_->WorkerConnected(id, hello, credits, link);
  });
  auto pending = std::make_shared<PendingMessages>();
  while (pending->Acquire(*context) && stream->Read(&message)) {
    // One closure per message, whatever it carries: results first, then the credits they return.
    executor_->Post([this, id, pending, message = std::move(message)]() mutable {
      if (message.has_heartbeat()) scheduler_->WorkerHeartbeat(id, message.heartbeat());
      for (auto& result : *message.mutable_results())
        scheduler_->WorkerResult(id, std::move(result));
      scheduler_->WorkerCredits(id, message.credits());
      pending->Release();
    });
    message = v1::WorkerMessage();
  }
  executor_->Post([this, id] { scheduler_->WorkerDisconnected(id); });
  spdlog::info("coordinator: worker stream {} ended", id);
  link->Stop();
  return grpc::Status::OK;
}

}  // namespace hl::coordinator
