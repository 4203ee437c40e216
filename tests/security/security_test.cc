// The cluster against hostile callers, as real processes on loopback: a coordinator started with
// TLS, a client CA, tokens and a data root (certificates from scripts/dev-certs.sh), and callers
// without TLS, without a token, with the wrong role, with another principal's job, posing as a
// worker, writing priors, reading files outside the data root, sending rooms and streams beyond
// the limits, and returning forged layouts.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/base/mutex.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "hyperlayout/v1/store.grpc.pb.h"
#include "hyperlayout/v1/worker.grpc.pb.h"
#include "rpc/transport.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;
namespace v1 = ::hyperlayout::v1;
using ::testing::HasSubstr;

constexpr char kAliceToken[] = "alice-token-0123456789";
constexpr char kBobToken[] = "bob-token-0123456789ab";
constexpr char kWorkerToken[] = "worker-token-0123456789";
constexpr char kAdminToken[] = "admin-token-0123456789";

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// grpc.health.v1.Health/Check on `channel` (an empty request: the server's overall health).
grpc::Status HealthCheck(const std::shared_ptr<grpc::Channel>& channel) {
  grpc::GenericStub generic(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  grpc::Slice empty("");
  grpc::ByteBuffer request(&empty, 1), response;
  std::atomic<bool> done{false};
  grpc::Status status;
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status s) {
                      status = std::move(s);
                      done = true;
                    });
  while (!done) std::this_thread::sleep_for(std::chrono::microseconds(200));
  return status;
}

class SecurityTest : public ::testing::Test {
 protected:
  // Certificates and tokens shared by the tests of this binary, made once.
  static void SetUpTestSuite() {
    certs_ = TestDir("security_certs");
    Child make({"/bin/bash", std::string(HL_SOURCE_DIR) + "/scripts/dev-certs.sh", certs_},
               TestDir("security_certs_make") + "/make");
    ASSERT_EQ(make.Wait(absl::Seconds(60)), 0) << make.Stderr();
    // Alice's token is given hashed, as an operator who keeps no secrets on the server would.
    WriteText(certs_ + "/test-tokens",
              absl::StrCat("# test principals\n", "sha256:", rpc::Sha256Hex(kAliceToken),
                           " alice client\n", kBobToken, " bob client\n", kWorkerToken,
                           " worker-1 worker\n", kAdminToken, " ops admin\n"));
  }

  void SetUp() override {
    dir_ = TestDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    store_ = dir_ + "/store";
    in_ = dir_ + "/data/in";
    MakeCorpusAndStore(300, dir_ + "/corpus", store_);
    CopyRooms(dir_ + "/corpus", 4, in_);
  }

  // The secured coordinator; returns its port.
  int StartCoordinator(std::vector<std::string> extra = {}) {
    const std::string port_file = dir_ + "/coordinator.port";
    std::vector<std::string> args = {"coordinator",
                                     "--listen",
                                     "127.0.0.1:0",
                                     "--store",
                                     store_,
                                     "--port-file",
                                     port_file,
                                     "--tls-cert",
                                     certs_ + "/server.pem",
                                     "--tls-key",
                                     certs_ + "/server.key",
                                     "--tls-client-ca",
                                     certs_ + "/ca.pem",
                                     "--tokens",
                                     certs_ + "/test-tokens",
                                     "--data-root",
                                     dir_ + "/data",
                                     "--heartbeat-timeout-ms",
                                     "1500",
                                     "--heartbeat-interval-ms",
                                     "100"};
    args.insert(args.end(), extra.begin(), extra.end());
    coordinator_ = std::make_unique<Child>(args, dir_ + "/coordinator");
    const int port = ReadPortFile(port_file);
    EXPECT_GT(port, 0) << coordinator_->Stderr();
    return port;
  }

  // A worker process with its client certificate and the worker token.
  void StartWorker(int port, const std::string& name) {
    WriteText(dir_ + "/worker.token", kWorkerToken);
    workers_.push_back(std::make_unique<Child>(
        std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                 "--slots", "1", "--id", name, "--tls-ca", certs_ + "/ca.pem",
                                 "--tls-cert", certs_ + "/worker.pem", "--tls-key",
                                 certs_ + "/worker.key", "--token-file", dir_ + "/worker.token"},
        dir_ + "/" + name));
  }

  // A channel to the coordinator: TLS unless `plaintext`, with `token` (none when empty), and the
  // worker's certificate when `worker_certificate`.
  std::shared_ptr<grpc::Channel> Channel(int port, const std::string& token,
                                         bool worker_certificate = false, bool plaintext = false) {
    rpc::TransportOptions options;
    if (!plaintext) options.tls_ca = certs_ + "/ca.pem";
    if (worker_certificate) {
      options.tls_cert = certs_ + "/worker.pem";
      options.tls_key = certs_ + "/worker.key";
    }
    options.token = token;
    grpc::ChannelArguments args;
    args.SetMaxSendMessageSize(64 << 20);
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
        rpc::MakeChannel(absl::StrCat("127.0.0.1:", port), options, args);
    EXPECT_TRUE(channel.ok()) << channel.status();
    return *channel;
  }

  // Submits the rooms of in_ as `token`'s job `job` over the API; returns the call's status.
  grpc::Status SubmitJob(int port, const std::string& token, const std::string& job,
                         int rooms = 1) {
    auto stub = v1::LayoutService::NewStub(Channel(port, token));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id(job);
    writer->Write(options);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(in_)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (int i = 0; i < rooms; ++i) {
      v1::SubmitJobRequest room;
      const std::string doc = ReadFile(files[static_cast<size_t>(i) % files.size()].string());
      // The corpus writes {"rooms": [room], ...}: the room object is the first '{' after '['.
      const size_t begin = doc.find('{', doc.find('[', doc.find("\"rooms\"")));
      int depth = 0;
      size_t end = begin;
      for (; end < doc.size(); ++end) {
        if (doc[end] == '{') ++depth;
        if (doc[end] == '}' && --depth == 0) break;
      }
      room.mutable_room()->mutable_room()->set_id(absl::StrCat("room-", i));
      room.mutable_room()->mutable_room()->set_sk_json(doc.substr(begin, end - begin + 1));
      if (!writer->Write(room)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  }

  static grpc::StatusCode GetJobCode(v1::LayoutService::Stub* stub, const std::string& job) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::GetJobRequest request;
    request.set_job_id(job);
    v1::JobStatus status;
    return stub->GetJob(&context, request, &status).error_code();
  }

  // Reads the job's events to its end: room results by room index.
  static std::map<int, std::vector<v1::RoomResult>> ReadResults(v1::LayoutService::Stub* stub,
                                                                const std::string& job) {
    std::map<int, std::vector<v1::RoomResult>> out;
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    v1::StreamJobEventsRequest request;
    request.set_job_id(job);
    auto reader = stub->StreamJobEvents(&context, request);
    v1::JobEventBatch batch;
    while (reader->Read(&batch)) {
      for (const v1::JobEvent& e : batch.events()) {
        if (e.has_room()) out[e.room().room_index()].push_back(e.room());
      }
    }
    grpc::Status s = reader->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
  }

  void TearDown() override {
    for (auto& w : workers_) w->Signal(SIGTERM);
    for (auto& w : workers_) w->Wait(absl::Seconds(10));
    if (coordinator_) {
      coordinator_->Signal(SIGTERM);
      coordinator_->Wait(absl::Seconds(10));
    }
  }

  static std::string certs_;
  std::string dir_, store_, in_;
  std::unique_ptr<Child> coordinator_;
  std::vector<std::unique_ptr<Child>> workers_;
};

std::string SecurityTest::certs_;

TEST_F(SecurityTest, PlaintextClientAgainstTlsServerFails) {
  const int port = StartCoordinator();
  auto stub = v1::LayoutService::NewStub(Channel(port, kAliceToken, false, /*plaintext=*/true));
  EXPECT_EQ(GetJobCode(stub.get(), "any"), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(SecurityTest, TokensRolesAndOwnersGiveTheRightCodes) {
  const int port = StartCoordinator();
  ASSERT_TRUE(SubmitJob(port, kAliceToken, "alice-job").ok());
  auto alice = v1::LayoutService::NewStub(Channel(port, kAliceToken));
  auto bob = v1::LayoutService::NewStub(Channel(port, kBobToken));
  auto nobody = v1::LayoutService::NewStub(Channel(port, ""));
  auto forged = v1::LayoutService::NewStub(Channel(port, "not-a-token-at-all-0000"));
  auto worker = v1::LayoutService::NewStub(Channel(port, kWorkerToken, true));
  auto admin = v1::LayoutService::NewStub(Channel(port, kAdminToken));

  EXPECT_EQ(GetJobCode(alice.get(), "alice-job"), grpc::StatusCode::OK);
  EXPECT_EQ(GetJobCode(nobody.get(), "alice-job"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(GetJobCode(forged.get(), "alice-job"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(GetJobCode(worker.get(), "alice-job"), grpc::StatusCode::PERMISSION_DENIED);
  // Another principal's job does not exist for bob: get, cancel and stream all say NOT_FOUND.
  EXPECT_EQ(GetJobCode(bob.get(), "alice-job"), grpc::StatusCode::NOT_FOUND);
  {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_job_id("alice-job");
    v1::JobStatus status;
    EXPECT_EQ(bob->CancelJob(&context, request, &status).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext context;
    v1::StreamJobEventsRequest request;
    request.set_job_id("alice-job");
    auto reader = bob->StreamJobEvents(&context, request);
    v1::JobEventBatch batch;
    EXPECT_FALSE(reader->Read(&batch));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {  // Resuming someone else's submission is refused the same way.
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = bob->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("alice-job");
    options.mutable_options()->set_resume(true);
    writer->Write(options);
    writer->WritesDone();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  ASSERT_TRUE(SubmitJob(port, kBobToken, "bob-job").ok());
  auto list = [](v1::LayoutService::Stub* stub) {
    grpc::ClientContext context;
    v1::ListJobsResponse response;
    EXPECT_TRUE(stub->ListJobs(&context, v1::ListJobsRequest(), &response).ok());
    std::map<std::string, std::string> owners;
    for (const auto& job : response.jobs()) owners[job.job_id()] = job.owner();
    return owners;
  };
  EXPECT_EQ(list(bob.get()), (std::map<std::string, std::string>{{"bob-job", "bob"}}));
  EXPECT_EQ(list(alice.get()), (std::map<std::string, std::string>{{"alice-job", "alice"}}));
  EXPECT_EQ(list(admin.get()),
            (std::map<std::string, std::string>{{"alice-job", "alice"}, {"bob-job", "bob"}}));
  {  // Admin pages through every job.
    grpc::ClientContext context;
    v1::ListJobsRequest request;
    request.set_page_size(1);
    v1::ListJobsResponse first;
    ASSERT_TRUE(admin->ListJobs(&context, request, &first).ok());
    ASSERT_EQ(first.jobs_size(), 1);
    EXPECT_EQ(first.jobs(0).job_id(), "alice-job");
    ASSERT_FALSE(first.next_page_token().empty());
    grpc::ClientContext context2;
    request.set_page_token(first.next_page_token());
    v1::ListJobsResponse second;
    ASSERT_TRUE(admin->ListJobs(&context2, request, &second).ok());
    ASSERT_EQ(second.jobs_size(), 1);
    EXPECT_EQ(second.jobs(0).job_id(), "bob-job");
    EXPECT_TRUE(second.next_page_token().empty());
  }
  // Admin may cancel anyone's job.
  {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_job_id("bob-job");
    v1::JobStatus status;
    EXPECT_TRUE(admin->CancelJob(&context, request, &status).ok());
  }
  // Health stays open: no token needed.
  grpc::Status health = HealthCheck(Channel(port, ""));
  EXPECT_TRUE(health.ok()) << health.error_message();
}

// The kubelet's gRPC probe speaks plaintext: a TLS coordinator's --health-listen port answers it
// without a token, and serves nothing but health checking.
TEST_F(SecurityTest, HealthPortAnswersPlaintextProbesOfATlsCoordinatorAndNothingElse) {
  const std::string health_port_file = dir_ + "/health.port";
  const int port =
      StartCoordinator({"--health-listen", "127.0.0.1:0", "--health-port-file", health_port_file});
  const int health_port = ReadPortFile(health_port_file);
  ASSERT_GT(health_port, 0) << coordinator_->Stderr();
  EXPECT_EQ(cluster_test::HealthCheck(health_port), "SERVING");
  EXPECT_EQ(cluster_test::HealthCheck(health_port, "liveness"), "SERVING");
  EXPECT_NE(cluster_test::HealthCheck(port), "SERVING");  // the main port speaks TLS only
  auto list_jobs = [](const std::shared_ptr<grpc::Channel>& channel) {
    auto stub = v1::LayoutService::NewStub(channel);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::ListJobsResponse response;
    return stub->ListJobs(&context, v1::ListJobsRequest(), &response).error_code();
  };
  EXPECT_EQ(list_jobs(Channel(health_port, kAdminToken, false, /*plaintext=*/true)),
            grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_EQ(list_jobs(Channel(port, kAdminToken)), grpc::StatusCode::OK);
}

// `hyperlayout jobs` as a user runs it: a client lists and cancels its own jobs only.
TEST_F(SecurityTest, JobsCommandShowsAndCancelsOnlyTheCallersJobs) {
  const int port = StartCoordinator();
  ASSERT_TRUE(SubmitJob(port, kAliceToken, "alice-job").ok());
  ASSERT_TRUE(SubmitJob(port, kBobToken, "bob-job").ok());
  WriteText(dir_ + "/alice.token", kAliceToken);
  WriteText(dir_ + "/admin.token", kAdminToken);
  auto jobs = [&](std::vector<std::string> args, const std::string& token_file) {
    args.insert(args.begin(), "jobs");
    args.insert(args.end(), {"--coordinator", absl::StrCat("127.0.0.1:", port), "--tls-ca",
                             certs_ + "/ca.pem", "--token-file", token_file});
    return std::make_unique<Child>(args, dir_ + "/jobs-" + args[1]);
  };
  auto alice_list = jobs({"list"}, dir_ + "/alice.token");
  ASSERT_EQ(alice_list->Wait(), 0) << alice_list->Stderr();
  EXPECT_THAT(alice_list->Stdout(), HasSubstr("alice-job"));
  EXPECT_THAT(alice_list->Stdout(), ::testing::Not(HasSubstr("bob-job")));
  auto alice_cancel = jobs({"cancel", "bob-job"}, dir_ + "/alice.token");
  EXPECT_EQ(alice_cancel->Wait(), 1);
  EXPECT_THAT(alice_cancel->Stderr(), HasSubstr("NOT_FOUND"));
  auto admin_cancel = jobs({"cancel", "bob-job", "--json"}, dir_ + "/admin.token");
  ASSERT_EQ(admin_cancel->Wait(), 0) << admin_cancel->Stderr();
  EXPECT_THAT(admin_cancel->Stdout(), HasSubstr("\"state\":\"JOB_CANCELLED\""));
  EXPECT_THAT(admin_cancel->Stdout(), HasSubstr("\"owner\":\"bob\""));
}

TEST_F(SecurityTest, FakeWorkerWithoutACertificateAndPriorWritesFromClientsAreRefused) {
  const int port = StartCoordinator();
  auto connect = [&](const std::string& token, bool certificate) {
    auto stub = v1::WorkerService::NewStub(Channel(port, token, certificate));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    auto stream = stub->Connect(&context);
    v1::WorkerMessage hello;
    hello.mutable_hello()->set_worker_id("fake");
    hello.mutable_hello()->set_slots(64);
    hello.set_credits(64);
    stream->Write(hello);
    v1::CoordinatorMessage message;
    bool got_task = false;
    while (stream->Read(&message)) {
      if (message.tasks_size() > 0) got_task = true;
    }
    EXPECT_FALSE(got_task);
    return stream->Finish().error_code();
  };
  ASSERT_TRUE(SubmitJob(port, kAliceToken, "victim").ok());
  EXPECT_EQ(connect(kWorkerToken, /*certificate=*/false), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(connect(kAliceToken, /*certificate=*/true), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(connect("", /*certificate=*/true), grpc::StatusCode::UNAUTHENTICATED);

  auto put = [&](const std::string& token, bool certificate) {
    auto stub = v1::PriorStoreService::NewStub(Channel(port, token, certificate));
    grpc::ClientContext context;
    v1::PutHyperRequest request;  // refused before it is read
    v1::PutHyperResponse response;
    return stub->PutHyper(&context, request, &response).error_code();
  };
  EXPECT_EQ(put(kAliceToken, true), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(put(kWorkerToken, false), grpc::StatusCode::PERMISSION_DENIED);
  {  // Reads stay open to clients (previews are labelled with catalog categories).
    auto stub = v1::PriorStoreService::NewStub(Channel(port, kAliceToken));
    grpc::ClientContext context;
    v1::StoreInfo info;
    EXPECT_TRUE(stub->GetInfo(&context, v1::GetInfoRequest(), &info).ok());
    EXPECT_GT(info.models(), 0);
  }
}

TEST_F(SecurityTest, SecuredClusterLaysOutEveryRoomForTheSubmitCommand) {
  const int port = StartCoordinator();
  StartWorker(port, "w0");
  WriteText(dir_ + "/alice.token", kAliceToken);
  Child submit({"submit", "--coordinator", absl::StrCat("127.0.0.1:", port), "--in", in_, "--out",
                dir_ + "/out", "--seed", "7", "--print-events", "--tls-ca", certs_ + "/ca.pem",
                "--token-file", dir_ + "/alice.token"},
               dir_ + "/submit");
  ASSERT_EQ(submit.Wait(absl::Seconds(120)), 0) << submit.Stderr();
  const auto received = ParseReceived(submit.Stdout());
  EXPECT_EQ(received.size(), 4u);
  for (const auto& [key, room] : received) EXPECT_TRUE(room.ok) << key.first;
  // Previews read the catalog through the same secured channel.
  EXPECT_TRUE(fs::exists(dir_ + "/out/previews")) << submit.Stderr();

  // The same without the token: refused with a message that says what to do.
  Child anonymous({"submit", "--coordinator", absl::StrCat("127.0.0.1:", port), "--in", in_,
                   "--out", dir_ + "/out2", "--tls-ca", certs_ + "/ca.pem", "--no-previews"},
                  dir_ + "/submit-anonymous");
  EXPECT_NE(anonymous.Wait(absl::Seconds(60)), 0);
  EXPECT_THAT(anonymous.Stderr(), HasSubstr("token"));
}

TEST_F(SecurityTest, DatasetPathIsConfinedToTheDataRoot) {
  const int port = StartCoordinator();
  StartWorker(port, "w0");
  fs::create_directories(dir_ + "/outside");
  CopyRooms(dir_ + "/corpus", 1, dir_ + "/outside");
  WriteText(dir_ + "/outside/secret.json", "{\"rooms\": [], \"apiKey\": \"s3cret\"}");
  fs::create_directory_symlink(dir_ + "/outside", dir_ + "/data/link");
  fs::create_directories(dir_ + "/data/mixed");
  CopyRooms(dir_ + "/corpus", 1, dir_ + "/data/mixed");
  fs::create_symlink(dir_ + "/outside/secret.json", dir_ + "/data/mixed/zz-secret.json");
  auto stub = v1::LayoutService::NewStub(Channel(port, kAliceToken));
  auto submit = [&](const std::string& job, const std::string& path) {
    return SubmitServerSide(stub.get(), job, path);
  };
  for (const std::string& path :
       {dir_ + "/outside", dir_ + "/outside/secret.json", dir_ + "/data/link",
        dir_ + "/data/../outside", std::string("../outside"), std::string("/etc/passwd"),
        std::string("/dev/zero"), dir_ + "/data/no-such-file"}) {
    grpc::Status s = submit("refused", path);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << path;
    EXPECT_THAT(s.error_message(), ::testing::Not(HasSubstr("s3cret")));
  }
  // Inside the root: relative to it, and a link in a folder that points out is that file's error.
  ASSERT_TRUE(submit("inside", "in").ok());
  auto results = ReadResults(stub.get(), "inside");
  EXPECT_EQ(results.size(), 4u);
  ASSERT_TRUE(submit("mixed", "mixed").ok());
  results = ReadResults(stub.get(), "mixed");
  ASSERT_EQ(results.size(), 2u);
  int refused = 0;
  for (const auto& [index, got] : results) {
    if (got[0].has_error()) {
      ++refused;
      EXPECT_EQ(got[0].error().code(), static_cast<int>(grpc::StatusCode::PERMISSION_DENIED));
      EXPECT_THAT(got[0].error().message(), ::testing::Not(HasSubstr("s3cret")));
    }
  }
  EXPECT_EQ(refused, 1);
}

TEST_F(SecurityTest, LimitsAnswerAndTheCoordinatorStaysResponsive) {
  const int port = StartCoordinator({"--max-open-submissions", "2", "--max-rooms-per-job", "3",
                                     "--submission-idle-timeout-s", "1"});
  auto stub = v1::LayoutService::NewStub(Channel(port, kAliceToken));
  // A 150,000-vertex polygon is refused while health checks keep answering within 100 ms.
  std::atomic<bool> stop{false};
  std::vector<int64_t> latencies_us;  // written by the prober only, read after it ends
  bool measuring = false;
  hl::base::Mutex mu;
  std::thread prober([&] {
    auto channel = Channel(port, "");
    while (!stop) {
      const auto start = std::chrono::steady_clock::now();
      EXPECT_TRUE(HealthCheck(channel).ok());
      const int64_t us = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::steady_clock::now() - start)
                             .count();
      {
        hl::base::MutexLock lock(&mu);
        if (measuring) latencies_us.push_back(us);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // connected and warm
  {
    hl::base::MutexLock lock(&mu);
    measuring = true;
  }
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("huge-polygon");
    request.mutable_room()->set_height(2.8);
    for (int i = 0; i < 150000; ++i) {
      const double a = 2 * M_PI * i / 150000.0;
      v1::Point2* p = request.mutable_room()->add_shape();
      p->set_x(5 * std::cos(a));
      p->set_z(5 * std::sin(a));
    }
    v1::LayoutRoomResponse response;
    const auto start = std::chrono::steady_clock::now();
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    const auto took = std::chrono::steady_clock::now() - start;
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), HasSubstr("huge-polygon"));
    EXPECT_THAT(s.error_message(), HasSubstr("vertices"));
    EXPECT_LT(took, std::chrono::seconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  prober.join();
  // Most checks answer within 100 ms (a single one can wait longer on a loaded machine: the
  // figure is printed).
  std::sort(latencies_us.begin(), latencies_us.end());
  ASSERT_GT(latencies_us.size(), 5u);
  const auto at = [&](double q) {
    return static_cast<double>(latencies_us[static_cast<size_t>(q * (latencies_us.size() - 1))]) /
           1000.0;
  };
  std::printf(
      "health checks during the 150,000-vertex room: %zu, median %.1f ms, p90 %.1f ms, "
      "max %.1f ms\n",
      latencies_us.size(), at(0.5), at(0.9), at(1.0));
  EXPECT_LT(at(0.9), 100.0);

  {  // Too many objects.
    grpc::ClientContext context;
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("crowded");
    request.mutable_room()->set_height(2.8);
    for (auto [x, z] : {std::pair{0, 0}, {10, 0}, {10, 10}, {0, 10}}) {
      v1::Point2* p = request.mutable_room()->add_shape();
      p->set_x(x);
      p->set_z(z);
    }
    for (int i = 0; i < 10000; ++i) {
      v1::Object* o = request.mutable_room()->add_objects();
      o->set_id(absl::StrCat("o", i));
      o->set_model_id("m");
    }
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), HasSubstr("objects exceeds the limit"));
  }
  // Rooms per job.
  grpc::Status s = SubmitJob(port, kAliceToken, "long-job", 5);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  // Open submissions per principal, and the idle timeout of a silent one.
  {
    struct Open {
      grpc::ClientContext context;
      v1::SubmitJobResponse response;
      std::unique_ptr<grpc::ClientWriter<v1::SubmitJobRequest>> writer;
    };
    std::vector<std::unique_ptr<Open>> open;
    for (int i = 0; i < 3; ++i) {
      auto o = std::make_unique<Open>();
      o->writer = stub->SubmitJob(&o->context, &o->response);
      open.push_back(std::move(o));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // all three reach the server
    std::vector<grpc::StatusCode> codes;
    for (auto& o : open) {
      o->writer->WritesDone();
      codes.push_back(o->writer->Finish().error_code());
    }
    std::sort(codes.begin(), codes.end());
    // One is refused at once; the two others end without options (INVALID_ARGUMENT).
    EXPECT_EQ(std::count(codes.begin(), codes.end(), grpc::StatusCode::RESOURCE_EXHAUSTED), 1);
  }
  {
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("silent");
    ASSERT_TRUE(writer->Write(options));
    // Silent past the idle timeout: the server cancels the stream (the client sees CANCELLED)
    // and the job stays unsealed, resumable, saying why.
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::CANCELLED);
    grpc::ClientContext get_context;
    v1::GetJobRequest get;
    get.set_job_id("silent");
    v1::JobStatus status;
    ASSERT_TRUE(stub->GetJob(&get_context, get, &status).ok());
    EXPECT_FALSE(status.sealed());
    EXPECT_THAT(status.message(), HasSubstr("sent nothing"));
  }
}

// What one message can make the coordinator hold stays bounded by the limits, whatever its rooms
// are: rooms that do not parse count toward the rooms per job like any other, and a huge room id
// (copied into each of a thousand results) is refused and quoted clipped.
TEST_F(SecurityTest, HostileRoomsStayWithinTheLimits) {
  const int port = StartCoordinator(
      {"--max-rooms-per-job", "3", "--max-layouts-per-job", "2500", "--max-waiting-calls", "2"});
  auto stub = v1::LayoutService::NewStub(Channel(port, kAliceToken));
  auto rooms_received = [&](const std::string& job) {
    grpc::ClientContext context;
    v1::GetJobRequest get;
    get.set_job_id(job);
    v1::JobStatus status;
    EXPECT_TRUE(stub->GetJob(&context, get, &status).ok());
    return status.rooms_received();
  };
  // One job of `layouts` per room whose rooms are `batch`, in one message.
  auto submit = [&](const std::string& job, int layouts, const v1::SubmitJobRequest& batch) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id(job);
    options.mutable_options()->set_layouts_per_room(layouts);
    writer->Write(options);
    writer->Write(batch);
    writer->WritesDone();
    return writer->Finish();
  };
  {  // 1,000 rooms that do not parse (an id that is not UTF-8), in one message.
    v1::SubmitJobRequest batch;
    for (int i = 0; i < 1000; ++i) {
      batch.mutable_rooms()->add_rooms()->mutable_room()->set_id(absl::StrCat("bad-", i, "\xff"));
    }
    const grpc::Status s = submit("unparsed", 1, batch);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
    EXPECT_EQ(rooms_received("unparsed"), 3);
  }
  {  // Three rooms of 1,000 layouts each: the third would pass 2,500 room layouts.
    v1::SubmitJobRequest batch;
    for (int i = 0; i < 3; ++i) batch.mutable_rooms()->add_rooms()->mutable_room()->set_id("r");
    const grpc::Status s = submit("many-layouts", 1000, batch);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("room layouts"));
    EXPECT_EQ(rooms_received("many-layouts"), 2);
  }
  {  // A negative submission index is an error, not a room skipped.
    v1::SubmitJobRequest batch;
    v1::SubmitRoom* room = batch.mutable_rooms()->add_rooms();
    room->mutable_room()->set_id("r");
    room->set_index(-1);
    const grpc::Status s = submit("negative", 1, batch);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("negative"));
  }
  {  // A 200,000-byte id, laid out 1,000 times.
    v1::SubmitJobRequest room;
    room.mutable_room()->mutable_room()->set_id(std::string(200000, 'x'));
    ASSERT_TRUE(submit("long-id", 1000, room).ok());
    const auto results = ReadResults(stub.get(), "long-id");
    ASSERT_EQ(results.size(), 1u);
    const std::vector<v1::RoomResult>& layouts = results.begin()->second;
    ASSERT_EQ(layouts.size(), 1000u);
    for (const v1::RoomResult& r : layouts) {
      ASSERT_EQ(r.error().code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
      EXPECT_THAT(r.error().message(), HasSubstr("room.id: 200000 bytes exceeds the limit"));
      EXPECT_LT(r.error().message().size(), 1000u);
      EXPECT_LT(r.room_id().size(), 1100u);
    }
  }
  // Event streams of a job that never ends (its submission stopped) each hold a thread: a third
  // is refused, and one opens again when one ends.
  struct Watch {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<v1::JobEventBatch>> reader;
  };
  auto watch = [&](Watch& w) {
    v1::StreamJobEventsRequest request;
    request.set_job_id("unparsed");
    w.reader = stub->StreamJobEvents(&w.context, request);
    v1::JobEventBatch batch;
    return w.reader->Read(&batch);
  };
  Watch first, second, third;
  ASSERT_TRUE(watch(first));
  ASSERT_TRUE(watch(second));
  EXPECT_FALSE(watch(third));
  EXPECT_EQ(third.reader->Finish().error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  first.context.TryCancel();
  EXPECT_EQ(first.reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The server sees the cancel on its next wake-up: a fourth stream opens within seconds.
  bool opened = false;
  for (int i = 0; i < 50 && !opened; ++i) {
    Watch w;
    opened = watch(w);
    if (!opened) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    } else {
      w.context.TryCancel();
    }
  }
  EXPECT_TRUE(opened);
  second.context.TryCancel();
  // The coordinator still answers.
  EXPECT_EQ(GetJobCode(stub.get(), "long-id"), grpc::StatusCode::OK);
}

TEST_F(SecurityTest, ServersRefuseNonLoopbackAddressesWithoutTlsAndTokens) {
  Child plain({"coordinator", "--listen", "0.0.0.0:0", "--store", store_}, dir_ + "/plain");
  EXPECT_EQ(plain.Wait(absl::Seconds(20)), 1);
  EXPECT_THAT(plain.Stderr(), HasSubstr("--insecure"));
  Child no_tokens({"coordinator", "--listen", "0.0.0.0:0", "--store", store_, "--tls-cert",
                   certs_ + "/server.pem", "--tls-key", certs_ + "/server.key"},
                  dir_ + "/no-tokens");
  EXPECT_EQ(no_tokens.Wait(absl::Seconds(20)), 1);
  EXPECT_THAT(no_tokens.Stderr(), HasSubstr("--tokens"));
  Child store({"store", "--listen", "0.0.0.0:0", "--store", store_}, dir_ + "/store-plain");
  EXPECT_EQ(store.Wait(absl::Seconds(20)), 1);
  EXPECT_THAT(store.Stderr(), HasSubstr("--insecure"));
  const std::string port_file = dir_ + "/insecure.port";
  Child insecure({"coordinator", "--listen", "0.0.0.0:0", "--store", store_, "--insecure",
                  "--port-file", port_file},
                 dir_ + "/insecure");
  EXPECT_GT(ReadPortFile(port_file), 0) << insecure.Stderr();
  insecure.Signal(SIGTERM);
  EXPECT_EQ(insecure.Wait(absl::Seconds(10)), 0);
}

// A compromised worker (it has a certificate and the worker token) returns NaN layouts: the
// coordinator rejects them, disconnects it, and an honest worker lays the room out.
TEST_F(SecurityTest, ForgedResultsAreRejectedAndAnotherWorkerLaysTheRoomOut) {
  const int port = StartCoordinator();
  ASSERT_TRUE(SubmitJob(port, kAliceToken, "target", 2).ok());
  auto stub = v1::WorkerService::NewStub(Channel(port, kWorkerToken, /*worker_certificate=*/true));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto stream = stub->Connect(&context);
  v1::WorkerMessage hello;
  hello.mutable_hello()->set_worker_id("forger");
  hello.mutable_hello()->set_slots(1);
  hello.set_credits(1);
  ASSERT_TRUE(stream->Write(hello));
  int forged = 0;
  v1::CoordinatorMessage message;
  while (stream->Read(&message)) {
    for (const v1::Task& task : message.tasks()) {
      v1::WorkerMessage reply;
      v1::TaskResult* result = reply.add_results();
      result->set_task_id(task.task_id());
      for (const v1::ShardUnit& unit : task.shard().units()) {
        v1::Room room;
        ASSERT_TRUE(room.ParseFromString(unit.room()));
        v1::UnitOutcome* outcome = result->add_units();
        outcome->set_unit(unit.unit());
        v1::RoomLayout* layout = outcome->mutable_layout();
        layout->set_room_id(room.id());
        for (const v1::Object& o : room.objects()) {
          v1::ObjectLayout* placed = layout->add_objects();
          placed->set_object_id(o.id());
          placed->set_placed(true);
          placed->mutable_transform()->set_x(std::nan(""));
        }
        ++forged;
      }
      reply.set_credits(1);
      stream->Write(reply);
    }
  }
  EXPECT_GE(forged, 1);
  grpc::Status ended = stream->Finish();
  EXPECT_FALSE(ended.ok());  // disconnected by the coordinator
  StartWorker(port, "honest");
  auto client = v1::LayoutService::NewStub(Channel(port, kAliceToken));
  const auto results = ReadResults(client.get(), "target");
  ASSERT_EQ(results.size(), 2u);
  for (const auto& [index, got] : results) {
    ASSERT_EQ(got.size(), 1u);
    EXPECT_FALSE(got[0].has_error()) << got[0].error().message();
    for (const auto& o : got[0].layout().objects()) {
      EXPECT_TRUE(std::isfinite(o.transform().x())) << o.object_id();
    }
  }
}

// A renewed certificate (here: from another CA) is served to new connections without a restart,
// and a connection opened before the renewal goes on.
TEST_F(SecurityTest, RenewedCertificateIsServedWithoutARestart) {
  const std::string tls = dir_ + "/tls";
  fs::create_directories(tls);
  for (const char* name : {"server.pem", "server.key", "ca.pem"}) {
    fs::copy_file(certs_ + "/" + name, tls + "/" + name);
  }
  const std::string port_file = dir_ + "/renew.port";
  coordinator_ = std::make_unique<Child>(
      std::vector<std::string>{"coordinator", "--listen", "127.0.0.1:0", "--store", store_,
                               "--port-file", port_file, "--tls-cert", tls + "/server.pem",
                               "--tls-key", tls + "/server.key", "--tokens",
                               certs_ + "/test-tokens"},
      dir_ + "/coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator_->Stderr();
  const std::string other = dir_ + "/other-ca";
  Child make({"/bin/bash", std::string(HL_SOURCE_DIR) + "/scripts/dev-certs.sh", other},
             dir_ + "/make-other");
  ASSERT_EQ(make.Wait(absl::Seconds(60)), 0) << make.Stderr();
  auto client_of = [&](const std::string& ca) {
    rpc::TransportOptions options;
    options.tls_ca = ca;
    options.token = kAdminToken;
    return v1::LayoutService::NewStub(*rpc::MakeChannel(absl::StrCat("127.0.0.1:", port), options));
  };
  auto list_code = [](v1::LayoutService::Stub* stub) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::ListJobsResponse response;
    return stub->ListJobs(&context, v1::ListJobsRequest(), &response).error_code();
  };
  auto old_client = client_of(certs_ + "/ca.pem");
  ASSERT_EQ(list_code(old_client.get()), grpc::StatusCode::OK);
  // Renewal: write the new key and certificate in place (the key first, then the certificate).
  fs::copy_file(other + "/server.key", tls + "/server.key", fs::copy_options::overwrite_existing);
  fs::copy_file(other + "/server.pem", tls + "/server.pem", fs::copy_options::overwrite_existing);
  auto new_client = client_of(other + "/ca.pem");
  grpc::StatusCode code = grpc::StatusCode::UNKNOWN;
  for (int i = 0; i < 40 && code != grpc::StatusCode::OK; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    new_client = client_of(other + "/ca.pem");
    code = list_code(new_client.get());
  }
  EXPECT_EQ(code, grpc::StatusCode::OK) << "the renewed certificate was not picked up";
  // The connection opened before the renewal keeps working.
  EXPECT_EQ(list_code(old_client.get()), grpc::StatusCode::OK);
}

TEST_F(SecurityTest, PythonClientConnectsWithTlsAndAToken) {
  const int port = StartCoordinator();
  StartWorker(port, "w0");
  const std::string stubs = GeneratePythonStubs(dir_);
  ASSERT_FALSE(stubs.empty());
  std::vector<fs::path> rooms;
  for (const auto& e : fs::directory_iterator(in_)) rooms.push_back(e.path());
  std::sort(rooms.begin(), rooms.end());
  WriteText(dir_ + "/alice.token", kAliceToken);
  Child client(
      {"/usr/bin/python3", std::string(HL_SOURCE_DIR) + "/tests/cluster/layout_room_client.py",
       "--address", absl::StrCat("127.0.0.1:", port), "--stubs", stubs, "--room", rooms[0].string(),
       "--tls-ca", certs_ + "/ca.pem", "--token-file", dir_ + "/alice.token"},
      dir_ + "/python");
  EXPECT_EQ(client.Wait(absl::Seconds(60)), 0) << client.Stdout() << client.Stderr();
  EXPECT_THAT(client.Stdout(), HasSubstr("layout ok"));
  EXPECT_THAT(client.Stdout(), HasSubstr("no token refused ok"));
  EXPECT_THAT(client.Stdout(), HasSubstr("health ok"));
}

}  // namespace
}  // namespace hl::cluster_test
