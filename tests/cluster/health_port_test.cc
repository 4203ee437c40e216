// The plaintext health port (--health-listen) of real processes: a coordinator answers health
// checks there and nothing else (tests/security: one with TLS); a worker's health follows its
// stream to the coordinator and the prior store; a standalone store's serves while it does.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "hyperlayout/v1/store.grpc.pb.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;
namespace v1 = ::hyperlayout::v1;

std::shared_ptr<grpc::Channel> Plaintext(int port) {
  return grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials());
}

class HealthPortTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    store_ = dir_ + "/store";
    MakeCorpusAndStore(60, dir_ + "/corpus", store_);
  }

  // Starts a process with `args` and `--health-listen 127.0.0.1:0`; returns its health port.
  int StartWithHealth(std::unique_ptr<Child>* child, std::vector<std::string> args,
                      const std::string& name) {
    const std::string port_file = dir_ + "/" + name + ".health-port";
    fs::remove(port_file);
    args.insert(args.end(), {"--health-listen", "127.0.0.1:0", "--health-port-file", port_file});
    *child = std::make_unique<Child>(args, dir_ + "/" + name);
    const int port = ReadPortFile(port_file);
    EXPECT_GT(port, 0) << (*child)->Stderr();
    return port;
  }

  std::string dir_, store_;
};

TEST_F(HealthPortTest, CoordinatorHealthPortAnswersHealthChecksAndNothingElse) {
  const std::string port_file = dir_ + "/coordinator.port";
  std::unique_ptr<Child> coordinator;
  const int health_port = StartWithHealth(
      &coordinator,
      {"coordinator", "--listen", "127.0.0.1:0", "--port-file", port_file, "--store", store_},
      "coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator->Stderr();
  ASSERT_GT(health_port, 0);
  ASSERT_NE(port, health_port);

  EXPECT_EQ(HealthCheck(health_port), "SERVING");
  EXPECT_EQ(HealthCheck(health_port, "liveness"), "SERVING");
  EXPECT_EQ(HealthCheck(health_port, "hyperlayout.v1.LayoutService"),
            absl::StrCat("code ", grpc::StatusCode::NOT_FOUND));
  EXPECT_EQ(HealthCheck(port), "SERVING");  // the main port's own health service agrees

  // No other service on the health port: the client API, the store the coordinator hosts and
  // reflection are UNIMPLEMENTED there.
  {
    auto stub = v1::LayoutService::NewStub(Plaintext(health_port));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::ListJobsResponse response;
    EXPECT_EQ(stub->ListJobs(&context, v1::ListJobsRequest(), &response).error_code(),
              grpc::StatusCode::UNIMPLEMENTED);
  }
  {
    auto stub = v1::PriorStoreService::NewStub(Plaintext(health_port));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::StoreInfo info;
    EXPECT_EQ(stub->GetInfo(&context, v1::GetInfoRequest(), &info).error_code(),
              grpc::StatusCode::UNIMPLEMENTED);
  }
  {
    grpc::GenericStub generic(Plaintext(health_port));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    grpc::CompletionQueue cq;
    auto call = generic.PrepareCall(
        &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
    call->StartCall(reinterpret_cast<void*>(1));
    grpc::Status status;
    call->Finish(&status, reinterpret_cast<void*>(2));
    void* tag = nullptr;
    bool ok = false;
    while (cq.Next(&tag, &ok) && tag != reinterpret_cast<void*>(2)) {
    }
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED) << status.error_message();
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
  }
  // The main port serves the client API.
  {
    auto stub = v1::LayoutService::NewStub(Plaintext(port));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::ListJobsResponse response;
    const grpc::Status listed = stub->ListJobs(&context, v1::ListJobsRequest(), &response);
    EXPECT_TRUE(listed.ok()) << listed.error_message();
  }

  coordinator->Signal(SIGTERM);
  EXPECT_EQ(coordinator->Wait(absl::Seconds(10)), 0) << coordinator->Stderr();
  EXPECT_NE(HealthCheck(health_port), "SERVING");
}

TEST_F(HealthPortTest, WorkerServesWhileConnectedAndTheStoreAnswers) {
  // A standalone store, so that it can be stopped under a running coordinator.
  const std::string store_port_file = dir_ + "/store.port";
  std::unique_ptr<Child> store;
  const int store_health = StartWithHealth(
      &store,
      {"store", "--listen", "127.0.0.1:0", "--store", store_, "--port-file", store_port_file},
      "store");
  const int store_port = ReadPortFile(store_port_file);
  ASSERT_GT(store_port, 0) << store->Stderr();
  EXPECT_EQ(HealthCheck(store_health), "SERVING");
  const std::string store_addr = absl::StrCat("127.0.0.1:", store_port);
  const std::string port_file = dir_ + "/coordinator.port";
  auto coordinator = std::make_unique<Child>(
      std::vector<std::string>{"coordinator", "--listen", "127.0.0.1:0", "--port-file", port_file,
                               "--store-addr", store_addr, "--heartbeat-interval-ms", "100"},
      dir_ + "/coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator->Stderr();

  std::unique_ptr<Child> worker;
  const int health = StartWithHealth(
      &worker,
      {"worker", "--coordinator", absl::StrCat("127.0.0.1:", port), "--slots", "1", "--id", "w0"},
      "worker");
  ASSERT_GT(health, 0);
  EXPECT_EQ(AwaitHealth(health, "SERVING", absl::Seconds(20)), "SERVING") << worker->Stderr();
  EXPECT_EQ(HealthCheck(health, "liveness"), "SERVING");

  // The store stops; the worker finds out with its first task, once the store client's retries
  // (20 s) are spent, and serves again when the store is back on the same port.
  store->Signal(SIGKILL);
  store->Wait();
  EXPECT_NE(HealthCheck(store_health), "SERVING");
  const std::string in = dir_ + "/in";
  CopyRooms(dir_ + "/corpus", 4, in);
  Child submit({"submit", "--coordinator", absl::StrCat("127.0.0.1:", port), "--in", in, "--out",
                dir_ + "/out", "--no-previews"},
               dir_ + "/submit");
  EXPECT_EQ(AwaitHealth(health, "NOT_SERVING", absl::Seconds(60)), "NOT_SERVING")
      << worker->Stdout();
  EXPECT_EQ(HealthCheck(health, "liveness"), "SERVING");
  fs::remove(store_port_file);
  store =
      std::make_unique<Child>(std::vector<std::string>{"store", "--listen", store_addr, "--store",
                                                       store_, "--port-file", store_port_file},
                              dir_ + "/store2");
  ASSERT_EQ(ReadPortFile(store_port_file), store_port) << store->Stderr();
  EXPECT_EQ(AwaitHealth(health, "SERVING", absl::Seconds(20)), "SERVING") << worker->Stderr();
  EXPECT_EQ(submit.Wait(absl::Seconds(60)), 0) << submit.Stderr();

  // The coordinator dies: the stream is down.
  coordinator->Signal(SIGKILL);
  coordinator->Wait();
  EXPECT_EQ(AwaitHealth(health, "NOT_SERVING", absl::Seconds(20)), "NOT_SERVING");
  EXPECT_EQ(HealthCheck(health, "liveness"), "SERVING");

  worker->Signal(SIGTERM);
  EXPECT_EQ(worker->Wait(absl::Seconds(10)), 0) << worker->Stderr();
  store->Signal(SIGTERM);
  EXPECT_EQ(store->Wait(absl::Seconds(10)), 0) << store->Stderr();
}

}  // namespace
}  // namespace hl::cluster_test
