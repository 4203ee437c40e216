// The coordinator listens before its journal is recovered (fast restart): until then its services
// refuse every call with UNAVAILABLE, naming the recovery, and serve normally after.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>

#include "coordinator/clock.h"
#include "coordinator/journal.h"
#include "coordinator/scheduler.h"
#include "coordinator/serial_executor.h"
#include "coordinator/services.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace hl::coordinator {
namespace {

namespace v1 = ::hyperlayout::v1;
using ::testing::HasSubstr;

TEST(RecoveryGateTest, CallsAreUnavailableUntilTheJournalIsRecovered) {
  RealClock clock;
  std::unique_ptr<Journal> journal = NewMemoryJournal();
  Scheduler scheduler(SchedulerOptions{}, &clock, journal.get(), nullptr);
  SerialExecutor executor;
  LayoutServiceImpl layout(&scheduler, &executor, ServiceOptions{}, rpc::Authenticator::Open());
  WorkerServiceImpl workers(&scheduler, &executor, rpc::Authenticator::Open());
  std::atomic<bool> recovered{false};
  layout.set_recovered(&recovered);
  workers.set_recovered(&recovered);
  grpc::ServerBuilder builder;
  builder.RegisterService(&layout);
  builder.RegisterService(&workers);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  std::shared_ptr<grpc::Channel> channel = server->InProcessChannel(grpc::ChannelArguments());
  auto stub = v1::LayoutService::NewStub(channel);
  auto worker_stub = v1::WorkerService::NewStub(channel);

  const auto get_job = [&] {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_job_id("nope");
    v1::JobStatus status;
    return stub->GetJob(&context, request, &status);
  };
  const auto list_jobs = [&] {
    grpc::ClientContext context;
    v1::ListJobsResponse jobs;
    return stub->ListJobs(&context, v1::ListJobsRequest(), &jobs);
  };
  const auto connect = [&] {
    grpc::ClientContext context;
    auto stream = worker_stub->Connect(&context);
    stream->WritesDone();
    v1::CoordinatorMessage message;
    while (stream->Read(&message)) {
    }
    return stream->Finish();
  };

  for (const grpc::Status& s : {get_job(), list_jobs(), connect()}) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_THAT(s.error_message(), HasSubstr("recovering its journal"));
  }
  recovered.store(true);
  EXPECT_EQ(get_job().error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(list_jobs().ok());
  EXPECT_NE(connect().error_code(), grpc::StatusCode::UNAVAILABLE);
  server->Shutdown();
  executor.Shutdown();
}

}  // namespace
}  // namespace hl::coordinator
