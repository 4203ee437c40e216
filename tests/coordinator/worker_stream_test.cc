// The coordinator's side of a worker stream: a worker that sends faster than the scheduler
// handles its messages is held back (the stream stops reading), instead of queueing a closure per
// message without bound.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <thread>

#include "absl/time/clock.h"
#include "coordinator/clock.h"
#include "coordinator/journal.h"
#include "coordinator/scheduler.h"
#include "coordinator/serial_executor.h"
#include "coordinator/services.h"
#include "core/base/mutex.h"
#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

namespace v1 = ::hyperlayout::v1;

TEST(WorkerStreamTest, AWorkerSendingFasterThanTheSchedulerIsHeldBack) {
  RealClock clock;
  std::unique_ptr<Journal> journal = NewMemoryJournal();
  Scheduler scheduler(SchedulerOptions{}, &clock, journal.get(), nullptr);
  SerialExecutor executor;
  WorkerServiceImpl workers(&scheduler, &executor, rpc::Authenticator::Open());
  std::atomic<bool> recovered{true};
  workers.set_recovered(&recovered);
  grpc::ServerBuilder builder;
  builder.RegisterService(&workers);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  auto stub = v1::WorkerService::NewStub(server->InProcessChannel(grpc::ChannelArguments()));

  // The scheduler is busy: its executor runs one long closure.
  base::Notification release;
  executor.Post([&] { release.WaitForNotification(); });

  constexpr int kMessages = 500;
  grpc::ClientContext context;
  auto stream = stub->Connect(&context);
  std::atomic<int> written{0};
  std::thread sender([&] {
    v1::WorkerMessage hello;
    hello.mutable_hello()->set_worker_id("fast");
    hello.mutable_hello()->set_slots(1);
    if (!stream->Write(hello)) return;
    for (int i = 0; i < kMessages; ++i) {
      v1::WorkerMessage beat;
      beat.mutable_heartbeat()->set_running(i);
      if (!stream->Write(beat)) return;
      ++written;
    }
    stream->WritesDone();
  });
  // However many messages the worker got out, the executor holds at most the bound of them (and
  // the hello's closure).
  const absl::Time end = absl::Now() + absl::Seconds(2);
  size_t most = 0;
  while (absl::Now() < end) {
    most = std::max(most, executor.queued());
    absl::SleepFor(absl::Milliseconds(10));
  }
  EXPECT_GT(written.load(), 0);
  EXPECT_LE(most, size_t{17});
  // Once the scheduler catches up, every message is read.
  release.Notify();
  sender.join();
  EXPECT_EQ(written.load(), kMessages);
  context.TryCancel();
  v1::CoordinatorMessage message;
  while (stream->Read(&message)) {
  }
  (void)stream->Finish();
  server->Shutdown();
  executor.Shutdown();
}

}  // namespace
}  // namespace hl::coordinator
