// grpc.health.v1.Health on the synchronous API: Check per service name, NOT_FOUND for a name
// never set, Watch sending the status and each change until shutdown, and the server's
// GetHealthCheckService() driving it, with no thread of gRPC's default (callback) service.
#include "rpc/health_service.h"

#include <grpcpp/grpcpp.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace hl::rpc {
namespace {

using grpc::health::v1::Health;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

class HealthServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    ServeHealth(builder, &health_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = Health::NewStub(server_->InProcessChannel(grpc::ChannelArguments()));
  }
  void TearDown() override {
    if (server_) server_->Shutdown();
  }

  // Check of `service`: its status, or -1 with the call's code in `*code`.
  int Check(const std::string& service, grpc::StatusCode* code = nullptr) {
    grpc::ClientContext context;
    HealthCheckRequest request;
    request.set_service(service);
    HealthCheckResponse response;
    const grpc::Status status = stub_->Check(&context, request, &response);
    if (code) *code = status.error_code();
    return status.ok() ? response.status() : -1;
  }

  HealthService health_;  // outlives server_
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<Health::Stub> stub_;
};

TEST_F(HealthServiceTest, CheckAnswersEachNameAndNotFoundForOneNeverSet) {
  EXPECT_EQ(Check(""), HealthCheckResponse::SERVING);
  grpc::StatusCode code = grpc::StatusCode::OK;
  EXPECT_EQ(Check("nope", &code), -1);
  EXPECT_EQ(code, grpc::StatusCode::NOT_FOUND);

  health_.SetServingStatus("liveness", true);
  health_.SetServingStatus("", false);
  EXPECT_EQ(Check("liveness"), HealthCheckResponse::SERVING);
  EXPECT_EQ(Check(""), HealthCheckResponse::NOT_SERVING);
  health_.SetServingStatus(true);  // every name
  EXPECT_EQ(Check(""), HealthCheckResponse::SERVING);

  health_.Shutdown();  // NOT_SERVING for all, whatever is set later
  health_.SetServingStatus("", true);
  EXPECT_EQ(Check(""), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(Check("liveness"), HealthCheckResponse::NOT_SERVING);
}

// The server's health check interface is the service: what the coordinator sets through it is
// what probes read.
TEST_F(HealthServiceTest, TheServersHealthCheckInterfaceDrivesTheService) {
  grpc::HealthCheckServiceInterface* interface = server_->GetHealthCheckService();
  ASSERT_NE(interface, nullptr);
  interface->SetServingStatus(false);
  EXPECT_EQ(Check(""), HealthCheckResponse::NOT_SERVING);
  interface->SetServingStatus("", true);
  EXPECT_EQ(Check(""), HealthCheckResponse::SERVING);
}

TEST_F(HealthServiceTest, WatchSendsTheStatusThenEachChangeAndEndsAtShutdown) {
  grpc::ClientContext context;
  HealthCheckRequest request;
  std::unique_ptr<grpc::ClientReader<HealthCheckResponse>> reader = stub_->Watch(&context, request);
  HealthCheckResponse response;
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  health_.SetServingStatus("other", false);  // another name: nothing sent for ""
  health_.SetServingStatus("", false);
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::NOT_SERVING);
  health_.SetServingStatus("", true);
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  health_.Shutdown();
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_FALSE(reader->Read(&response));
  EXPECT_TRUE(reader->Finish().ok());
}

TEST_F(HealthServiceTest, WatchOfAnUnknownNameSaysSoAndSeesItAppear) {
  grpc::ClientContext context;
  HealthCheckRequest request;
  request.set_service("later");
  std::unique_ptr<grpc::ClientReader<HealthCheckResponse>> reader = stub_->Watch(&context, request);
  HealthCheckResponse response;
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVICE_UNKNOWN);
  health_.SetServingStatus("later", true);
  ASSERT_TRUE(reader->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  context.TryCancel();  // the client leaves: the watch ends
  while (reader->Read(&response)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

// No credentials are needed, so what a caller can make the service hold is bounded: a name
// past kMaxNameBytes is refused, and Watches past kMaxWatches (each holds a thread) too.
TEST_F(HealthServiceTest, LongNamesAndWatchesPastTheLimitAreRefused) {
  grpc::StatusCode code = grpc::StatusCode::OK;
  EXPECT_EQ(Check(std::string(HealthService::kMaxNameBytes + 1, 'x'), &code), -1);
  EXPECT_EQ(code, grpc::StatusCode::INVALID_ARGUMENT);

  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<HealthCheckResponse>>> watches;
  HealthCheckRequest request;
  HealthCheckResponse response;
  for (int i = 0; i < HealthService::kMaxWatches; ++i) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    watches.push_back(stub_->Watch(contexts.back().get(), request));
    ASSERT_TRUE(watches.back()->Read(&response)) << i;  // open: it sent the status
  }
  {
    grpc::ClientContext context;
    auto refused = stub_->Watch(&context, request);
    EXPECT_FALSE(refused->Read(&response));
    EXPECT_EQ(refused->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  EXPECT_EQ(Check(""), HealthCheckResponse::SERVING);  // Check still answers
  // One watch ends: another may open.
  contexts[0]->TryCancel();
  while (watches[0]->Read(&response)) {
  }
  (void)watches[0]->Finish();
  bool opened = false;
  for (int attempt = 0; attempt < 50 && !opened; ++attempt) {  // its handler ends within 200 ms
    grpc::ClientContext context;
    auto again = stub_->Watch(&context, request);
    opened = again->Read(&response);
    context.TryCancel();
    while (again->Read(&response)) {
    }
    (void)again->Finish();
    if (!opened) absl::SleepFor(absl::Milliseconds(20));
  }
  EXPECT_TRUE(opened);
  for (size_t i = 1; i < contexts.size(); ++i) contexts[i]->TryCancel();
  for (size_t i = 1; i < watches.size(); ++i) {
    while (watches[i]->Read(&response)) {
    }
    (void)watches[i]->Finish();
  }
}

// gRPC's default health service runs on the callback API, whose "nexting_thread"s wake at every
// event of the process; a server with this service has none.
TEST_F(HealthServiceTest, NoCallbackThreadsRun) {
  EXPECT_EQ(Check(""), HealthCheckResponse::SERVING);
  int callback_threads = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    std::getline(comm, name);
    if (name == "nexting_thread") ++callback_threads;
  }
  EXPECT_EQ(callback_threads, 0);
}

}  // namespace
}  // namespace hl::rpc
