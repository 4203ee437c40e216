// The cluster as users run it: `hyperlayout coordinator`, `worker` and `submit` processes on
// loopback ports chosen by the OS. Workers and the coordinator are killed mid-job; the client must
// still receive every room exactly once, with the layouts `hyperlayout layout` writes.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/time/clock.h"
#include "coordinator/job_client.h"
#include "coordinator/room_intake.h"
#include "core/corpus/corpus.h"
#include "core/formats/sk_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "rapidjson/document.h"
#include "store/rocksdb_store.h"
#include "tests/cluster/cluster_helpers.h"
#include "tests/testing/scene_builders.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;
namespace v1 = ::hyperlayout::v1;
using ::testing::HasSubstr;
using ::testing::Not;

void WriteFileText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Each (room id, layout index) of `received` arrived exactly once, and there are `units` of them;
// with `all_ok`, each is a layout.
using Received = std::multimap<std::pair<std::string, int>, ReceivedRoom>;
void ExpectEveryUnitOnce(const Received& received, size_t units, bool all_ok) {
  std::map<std::pair<std::string, int>, int> counts;
  for (const auto& [key, r] : received) {
    ++counts[key];
    if (all_ok) {
      EXPECT_TRUE(r.ok) << key.first;
    }
  }
  EXPECT_EQ(counts.size(), units);
  for (const auto& [key, n] : counts) EXPECT_EQ(n, 1) << key.first << "#" << key.second;
}

class ClusterTest : public ::testing::Test {
 protected:
  // A corpus of `corpus_rooms` rooms with its priors, and the first `input_rooms` as the job.
  void Prepare(int corpus_rooms, int input_rooms) {
    dir_ = TestDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    store_ = dir_ + "/store";
    in_ = dir_ + "/in";
    MakeCorpusAndStore(corpus_rooms, dir_ + "/corpus", store_);
    CopyRooms(dir_ + "/corpus", input_rooms, in_);
  }

  // Starts the coordinator (port 0 the first time, then the same port) and returns its port. It
  // hosts the store in store_ unless `extra` names a standalone one (--store-addr).
  int StartCoordinator(int port = 0, std::vector<std::string> extra = {}) {
    const std::string port_file = dir_ + "/coordinator.port";
    fs::remove(port_file);
    if (std::find(extra.begin(), extra.end(), "--store-addr") == extra.end()) {
      extra.insert(extra.end(), {"--store", store_});
    }
    std::vector<std::string> args = {"coordinator",
                                     "--listen",
                                     absl::StrCat("127.0.0.1:", port),
                                     "--state",
                                     dir_ + "/state",
                                     "--port-file",
                                     port_file,
                                     "--heartbeat-timeout-ms",
                                     "1500",
                                     "--heartbeat-interval-ms",
                                     "100"};
    args.insert(args.end(), extra.begin(), extra.end());
    coordinator_ =
        std::make_unique<Child>(args, absl::StrCat(dir_, "/coordinator", ++coordinator_runs_));
    const int bound = ReadPortFile(port_file);
    EXPECT_GT(bound, 0) << coordinator_->Stderr();
    return bound;
  }

  void StartWorkers(int n, int port) {
    for (int i = 0; i < n; ++i) {
      workers_.push_back(std::make_unique<Child>(
          std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                   "--slots", "1", "--prefetch", "1", "--id", absl::StrCat("w", i)},
          absl::StrCat(dir_, "/worker", i)));
    }
  }

  std::unique_ptr<Child> Submit(int port, const std::string& out, std::vector<std::string> extra,
                                const std::string& log) {
    std::vector<std::string> args = {"submit",
                                     "--coordinator",
                                     absl::StrCat("127.0.0.1:", port),
                                     "--in",
                                     in_,
                                     "--out",
                                     out,
                                     "--seed",
                                     "7",
                                     "--print-events",
                                     "--no-previews"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<Child>(args, dir_ + "/" + log);
  }

  void StopCluster() {
    for (auto& w : workers_) w->Signal(SIGTERM);
    for (auto& w : workers_) w->Wait(absl::Seconds(10));
    if (coordinator_) {
      coordinator_->Signal(SIGTERM);
      EXPECT_EQ(coordinator_->Wait(absl::Seconds(10)), 0) << coordinator_->Stderr();
    }
  }

  // `hyperlayout layout` on the same input, priors and seed (the store must not be open elsewhere).
  std::string SingleProcessLayouts(std::vector<std::string> extra) {
    std::string out = dir_ + "/single";
    std::vector<std::string> args = {"layout", "--store", store_,   "--in", in_,
                                     "--out",  out,       "--seed", "7",    "--no-previews"};
    args.insert(args.end(), extra.begin(), extra.end());
    Child layout(args, dir_ + "/layout");
    EXPECT_EQ(layout.Wait(absl::Seconds(60)), 0) << layout.Stderr();
    return out;
  }

  static int64_t NumberAfter(const std::string& text, const std::string& pattern) {
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(pattern))) return -1;
    int64_t v = -1;
    return absl::SimpleAtoi(m[1].str(), &v) ? v : -1;
  }

  std::string dir_, store_, in_;
  std::unique_ptr<Child> coordinator_;
  int coordinator_runs_ = 0;
  std::vector<std::unique_ptr<Child>> workers_;
};

TEST_F(ClusterTest, KilledWorkerLosesNoRoomAndLayoutsEqualSingleProcess) {
  Prepare(300, 200);
  const int port = StartCoordinator(0, {"--shard-size", "4"});
  ASSERT_GT(port, 0);
  StartWorkers(3, port);
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {"--layouts-per-room", "5"}, "submit");
  ASSERT_TRUE(WaitForResults(submit->stdout_path(), 100)) << submit->Stderr();
  workers_[1]->Signal(SIGKILL);
  ASSERT_EQ(submit->Wait(absl::Seconds(60)), 0) << submit->Stderr();
  const std::string printed = submit->Stdout();

  // Every (room, layout index) exactly once.
  auto received = ParseReceived(printed);
  EXPECT_EQ(received.size(), 1000u);
  ExpectEveryUnitOnce(received, 1000, true);
  // The killed worker held tasks: they were re-assigned.
  EXPECT_GE(NumberAfter(printed, "([0-9]+) reassignments"), 1) << printed;
  StopCluster();

  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(out);
  const std::map<std::string, std::string> single =
      LayoutsWithoutTiming(SingleProcessLayouts({"--layouts-per-room", "5"}));
  ASSERT_EQ(cluster.size(), 1000u);  // 200 files x 5 layouts
  ASSERT_EQ(cluster.size(), single.size());
  for (const auto& [name, text] : single) {
    auto it = cluster.find(name);
    ASSERT_NE(it, cluster.end()) << name;
    EXPECT_EQ(it->second, text) << name;
  }
  // stats.json carries the same rooms in the same order.
  EXPECT_EQ(std::regex_replace(ReadFile(out + "/stats.json"), std::regex("[0-9.]+"), "N"),
            std::regex_replace(ReadFile(dir_ + "/single/stats.json"), std::regex("[0-9.]+"), "N"));
}

TEST_F(ClusterTest, RestartedCoordinatorResumesAndReattachedClientGetsTheRest) {
  Prepare(300, 150);
  const int port = StartCoordinator(0, {"--shard-size", "2"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  const std::string out = dir_ + "/cluster";
  // This client gives up when the coordinator goes away; a second one re-attaches.
  auto first = Submit(port, out, {"--layouts-per-room", "4", "--reconnect-s", "0"}, "submit1");
  ASSERT_TRUE(WaitForResults(first->stdout_path(), 40)) << first->Stderr();
  coordinator_->Signal(SIGKILL);
  EXPECT_NE(first->Wait(absl::Seconds(30)), 0);  // its stream broke
  const std::string printed1 = first->Stdout();
  std::smatch job;
  ASSERT_TRUE(std::regex_search(printed1, job, std::regex("job ([^\\s]+)"))) << printed1;
  auto before = ParseReceived(printed1);
  ASSERT_GE(before.size(), 40u);
  ASSERT_LT(before.size(), 600u) << "the job finished before the coordinator was killed";

  ASSERT_EQ(StartCoordinator(port, {"--shard-size", "2"}), port);
  auto second = Submit(port, out, {"--job", job[1].str()}, "submit2");
  ASSERT_EQ(second->Wait(absl::Seconds(60)), 0) << second->Stderr();
  auto after = ParseReceived(second->Stdout());

  // The two runs together received every unit once: the re-attached client got all the rest.
  std::map<std::pair<std::string, int>, int> counts;
  for (const auto& [key, r] : before) ++counts[key];
  for (const auto& [key, r] : after) ++counts[key];
  EXPECT_EQ(counts.size(), 600u);
  for (const auto& [key, n] : counts) EXPECT_EQ(n, 1) << key.first << "#" << key.second;
  EXPECT_EQ(before.size() + after.size(), 600u);
  EXPECT_EQ(LayoutsWithoutTiming(out).size(), 600u);
  StopCluster();
}

// The coordinator is killed twice while a client submits and receives, and restarted on the same
// port: the one client (which reconnects by default) resumes the submission and the event stream
// by itself, and ends with every unit exactly once, with the single-process layouts.
TEST_F(ClusterTest, ClientReconnectsThroughCoordinatorRestartsAndGetsEveryRoomOnce) {
  Prepare(300, 150);
  const int port = StartCoordinator(0, {"--shard-size", "2"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {"--layouts-per-room", "4"}, "submit");
  for (const int results : {30, 200}) {
    ASSERT_TRUE(WaitForResults(submit->stdout_path(), results)) << submit->Stderr();
    coordinator_->Signal(SIGKILL);
    coordinator_->Wait();
    absl::SleepFor(absl::Milliseconds(500));
    ASSERT_EQ(StartCoordinator(port, {"--shard-size", "2"}), port);
  }
  ASSERT_EQ(submit->Wait(absl::Seconds(120)), 0) << submit->Stderr();
  EXPECT_THAT(submit->Stderr(), HasSubstr("trying again"));
  const auto received = ParseReceived(submit->Stdout());
  ExpectEveryUnitOnce(received, 600, false);
  StopCluster();
  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(out);
  const std::map<std::string, std::string> single =
      LayoutsWithoutTiming(SingleProcessLayouts({"--layouts-per-room", "4"}));
  ASSERT_EQ(cluster.size(), 600u);
  EXPECT_EQ(cluster, single);
}

TEST_F(ClusterTest, StandaloneStoreServesTheClusterAndFinishedJobsAreListed) {
  Prepare(300, 30);
  const std::string store_port_file = dir_ + "/store.port";
  Child store(
      {"store", "--listen", "127.0.0.1:0", "--store", store_, "--port-file", store_port_file},
      dir_ + "/store");
  const int store_port = ReadPortFile(store_port_file);
  ASSERT_GT(store_port, 0) << store.Stderr();
  const int port = StartCoordinator(0, {"--store-addr", absl::StrCat("127.0.0.1:", store_port)});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {}, "submit");
  ASSERT_EQ(submit->Wait(absl::Seconds(60)), 0) << submit->Stderr();
  std::smatch job;
  const std::string printed = submit->Stdout();
  ASSERT_TRUE(std::regex_search(printed, job, std::regex("job ([^\\s]+)"))) << printed;

  // The finished job is listed with its state and counts.
  auto stub = v1::LayoutService::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub->ListJobs(&context, v1::ListJobsRequest(), &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 1);
  EXPECT_EQ(jobs.jobs(0).job_id(), job[1].str());
  EXPECT_EQ(jobs.jobs(0).state(), v1::JOB_DONE);
  EXPECT_EQ(jobs.jobs(0).progress().units_total(), 30);
  EXPECT_EQ(jobs.jobs(0).progress().units_done() + jobs.jobs(0).progress().units_failed(), 30);

  // A second submission with previews and --json: its report page has every room's preview and
  // 3D scene, labelled from the standalone store through the coordinator, and its summary is one
  // JSON object on stdout.
  const std::string reported = dir_ + "/reported";
  Child second({"submit", "--coordinator", absl::StrCat("127.0.0.1:", port), "--in", in_, "--out",
                reported, "--seed", "7", "--json"},
               dir_ + "/submit-json");
  ASSERT_EQ(second.Wait(absl::Seconds(60)), 0) << second.Stderr();
  EXPECT_THAT(second.Stderr(), Not(HasSubstr("no previews")));
  rapidjson::Document summary;
  summary.Parse(second.Stdout().c_str());
  ASSERT_FALSE(summary.HasParseError()) << second.Stdout();
  EXPECT_EQ(std::string(summary["state"].GetString()), "JOB_DONE");
  EXPECT_EQ(summary["room_layouts"].GetInt(), 30);
  EXPECT_EQ(summary["failed"].GetInt(), 0);
  EXPECT_EQ(std::string(summary["out"].GetString()), reported);
  EXPECT_TRUE(fs::exists(reported + "/index.html"));
  EXPECT_TRUE(fs::exists(reported + "/vendor/three.min.js"));
  for (const char* folder : {"/previews", "/scenes"}) {
    EXPECT_EQ(std::distance(fs::directory_iterator(reported + folder), fs::directory_iterator{}),
              30)
        << folder;
  }
  StopCluster();
  store.Signal(SIGTERM);
  ASSERT_EQ(store.Wait(absl::Seconds(10)), 0) << store.Stderr();

  // Priors (and the hyper-relations the workers stored) came from the standalone store: the
  // layouts are those of a single process reading it.
  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(out);
  const std::map<std::string, std::string> single = LayoutsWithoutTiming(SingleProcessLayouts({}));
  ASSERT_EQ(cluster.size(), 30u);
  EXPECT_EQ(cluster, single);
}

// The standalone store is killed before a job and restarted on the same port a few seconds into
// it: the workers' store calls are infrastructure errors, retried (or their tasks returned, charged
// to no room), so every room ends laid out, none failed, each once, with the single-process bytes.
TEST_F(ClusterTest, StoreOutageIsRetriedAndFailsNoRoom) {
  Prepare(300, 40);
  const std::string store_port_file = dir_ + "/store.port";
  auto store = std::make_unique<Child>(
      std::vector<std::string>{"store", "--listen", "127.0.0.1:0", "--store", store_, "--port-file",
                               store_port_file},
      dir_ + "/store");
  const int store_port = ReadPortFile(store_port_file);
  ASSERT_GT(store_port, 0) << store->Stderr();
  const std::string store_addr = absl::StrCat("127.0.0.1:", store_port);
  const int port = StartCoordinator(0, {"--store-addr", store_addr, "--shard-size", "4"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  absl::SleepFor(absl::Seconds(1));  // the workers connect to the store
  store->Signal(SIGKILL);
  store->Wait(absl::Seconds(10));
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {}, "submit");
  absl::SleepFor(absl::Seconds(3));
  std::filesystem::remove(store_port_file);
  store =
      std::make_unique<Child>(std::vector<std::string>{"store", "--listen", store_addr, "--store",
                                                       store_, "--port-file", store_port_file},
                              dir_ + "/store2");
  ASSERT_EQ(ReadPortFile(store_port_file), store_port) << store->Stderr();
  ASSERT_EQ(submit->Wait(absl::Seconds(90)), 0) << submit->Stderr();
  const std::string printed = submit->Stdout();

  auto received = ParseReceived(printed);
  std::map<std::pair<std::string, int>, int> counts;
  for (const auto& [key, r] : received) {
    ++counts[key];
    EXPECT_TRUE(r.ok) << key.first << "\n" << printed;
  }
  EXPECT_EQ(counts.size(), 40u) << printed;
  for (const auto& [key, n] : counts) EXPECT_EQ(n, 1) << key.first;
  StopCluster();
  store->Signal(SIGTERM);
  ASSERT_EQ(store->Wait(absl::Seconds(10)), 0) << store->Stderr();

  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(out);
  const std::map<std::string, std::string> single = LayoutsWithoutTiming(SingleProcessLayouts({}));
  ASSERT_EQ(cluster.size(), 40u);
  EXPECT_EQ(cluster, single);
}

// Hyper-relations in the store's current version.
int64_t HyperCount(const std::string& store_dir) {
  absl::StatusOr<std::unique_ptr<store::PriorStore>> store = store::OpenRocksDbStore(store_dir);
  EXPECT_TRUE(store.ok()) << store.status();
  if (!store.ok()) return -1;
  absl::StatusOr<store::StoreStats> stats = (*store)->Stats();
  EXPECT_TRUE(stats.ok());
  return stats.ok() ? static_cast<int64_t>(stats->hyper) : -1;
}

TEST_F(ClusterTest, EachMissingHyperRelationIsGeneratedOnceAndLayoutsDoNotDependOnTheStore) {
  Prepare(300, 150);
  ASSERT_EQ(HyperCount(store_), 0);
  // How many distinct keys the job needs: a single-process run on a copy of the fresh store.
  const std::string fresh = dir_ + "/store-copy";
  CopyDir(store_, fresh);
  Child single({"layout", "--store", fresh, "--in", in_, "--out", dir_ + "/single-fresh", "--seed",
                "7", "--layouts-per-room", "3", "--no-previews"},
               dir_ + "/layout");
  ASSERT_EQ(single.Wait(absl::Seconds(60)), 0) << single.Stderr();
  const int64_t distinct = HyperCount(fresh);
  ASSERT_GT(distinct, 0);

  const int port = StartCoordinator(0, {"--shard-size", "4"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  auto submit = Submit(port, dir_ + "/cluster", {"--layouts-per-room", "3"}, "submit");
  ASSERT_EQ(submit->Wait(absl::Seconds(60)), 0) << submit->Stderr();
  const std::string printed = submit->Stdout();
  const int64_t generated = NumberAfter(printed, "([0-9]+) hyper-relations generated");
  const int64_t waited = NumberAfter(printed, "([0-9]+) rooms waited for them");
  StopCluster();
  // Every layout of a waiting room (3 per room, in different shards on different workers) missed
  // the same keys, and rooms share keys; still one generation task per key.
  EXPECT_GT(waited, 1) << printed;
  EXPECT_EQ(generated, distinct) << printed;
  EXPECT_EQ(HyperCount(store_), distinct);
  // Layouts do not depend on the store's state (issue 9 item 7): the cluster's, whose
  // hyper-relations one worker generated for the other, equal those of the single process that
  // generated them itself on a fresh store, and those of a single process on the warmed store.
  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(dir_ + "/cluster");
  const std::map<std::string, std::string> fresh_single =
      LayoutsWithoutTiming(dir_ + "/single-fresh");
  const std::map<std::string, std::string> warmed_single =
      LayoutsWithoutTiming(SingleProcessLayouts({"--layouts-per-room", "3"}));
  ASSERT_EQ(cluster.size(), 450u);  // 150 files x 3 layouts
  EXPECT_TRUE(cluster == fresh_single);
  EXPECT_TRUE(cluster == warmed_single);
}

TEST_F(ClusterTest, PythonClientGeneratedFromTheProtosLaysOutARoom) {
  Prepare(300, 3);
  const int port = StartCoordinator();
  ASSERT_GT(port, 0);
  StartWorkers(1, port);
  const std::string stubs = GeneratePythonStubs(dir_);
  ASSERT_FALSE(stubs.empty());
  std::vector<fs::path> rooms;
  for (const auto& e : fs::directory_iterator(in_)) rooms.push_back(e.path());
  std::sort(rooms.begin(), rooms.end());
  Child client({"/usr/bin/python3",
                std::string(HL_SOURCE_DIR) + "/tests/cluster/layout_room_client.py", "--address",
                absl::StrCat("127.0.0.1:", port), "--stubs", stubs, "--room", rooms[0].string()},
               dir_ + "/python");
  EXPECT_EQ(client.Wait(absl::Seconds(60)), 0) << client.Stdout() << client.Stderr();
  EXPECT_THAT(client.Stdout(), HasSubstr("layout ok"));
  EXPECT_THAT(client.Stdout(), HasSubstr("invalid argument ok"));
  EXPECT_THAT(client.Stdout(), HasSubstr("health ok"));
  EXPECT_THAT(client.Stdout(), HasSubstr("reflection ok"));
  StopCluster();
}

TEST_F(ClusterTest, BadInputGetsTheRightStatusAndTheOtherRoomsGoOn) {
  Prepare(300, 2);
  const int port = StartCoordinator();
  ASSERT_GT(port, 0);
  StartWorkers(1, port);
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(64 << 20);
  auto channel = grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", port),
                                           grpc::InsecureChannelCredentials(), args);
  auto stub = v1::LayoutService::NewStub(channel);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(in_)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  // The corpus writes one room per document: {"rooms": [room], ...}; take the room object.
  auto room_json = [](const fs::path& file) {
    const std::string doc = ReadFile(file.string());
    const size_t open = doc.find('[', doc.find("\"rooms\""));
    int depth = 0;
    size_t i = open + 1;
    const size_t begin = doc.find('{', i);
    for (i = begin; i < doc.size(); ++i) {
      if (doc[i] == '{') ++depth;
      if (doc[i] == '}' && --depth == 0) break;
    }
    return doc.substr(begin, i - begin + 1);
  };

  {  // Malformed room: INVALID_ARGUMENT naming the room and the field.
    grpc::ClientContext context;
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("bad-room");
    request.mutable_room()->add_shape()->set_x(1);
    request.mutable_room()->add_shape()->set_z(1);
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), HasSubstr("bad-room"));
    EXPECT_THAT(s.error_message(), ::testing::AnyOf(HasSubstr("shape"), HasSubstr("Shape")));
  }
  {  // Oversize room: RESOURCE_EXHAUSTED.
    grpc::ClientContext context;
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("huge");
    request.mutable_room()->set_sk_json(std::string(5 << 20, ' '));
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(s.error_message(), HasSubstr("huge"));
  }
  {  // A layout index out of range, without a deadline: INVALID_ARGUMENT at once.
    grpc::ClientContext context;
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("minus-one");
    request.mutable_room()->set_sk_json(room_json(files[0]));
    request.set_layout_index(-1);
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(s.error_message(), HasSubstr("layout_index"));
  }
  {  // SK JSON nested 100,000 levels deep: INVALID_ARGUMENT, and the coordinator lives on.
    grpc::ClientContext context;
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("deep");
    request.mutable_room()->set_sk_json(std::string(100000, '[') + std::string(100000, ']'));
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("deep"));
    EXPECT_TRUE(coordinator_->running());
  }
  {  // Unknown job id: NOT_FOUND from every call that names one.
    grpc::ClientContext c1, c2, c3;
    v1::GetJobRequest get;
    get.set_job_id("no-such-job");
    v1::JobStatus status;
    EXPECT_EQ(stub->GetJob(&c1, get, &status).error_code(), grpc::StatusCode::NOT_FOUND);
    v1::CancelJobRequest cancel;
    cancel.set_job_id("no-such-job");
    EXPECT_EQ(stub->CancelJob(&c2, cancel, &status).error_code(), grpc::StatusCode::NOT_FOUND);
    v1::StreamJobEventsRequest events;
    events.set_job_id("no-such-job");
    auto reader = stub->StreamJobEvents(&c3, events);
    v1::JobEventBatch batch;
    while (reader->Read(&batch)) {
    }
    grpc::Status s = reader->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(s.error_message(), HasSubstr("no-such-job"));
  }
  {  // A good room through the unary call, with a deadline.
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::LayoutRoomRequest request;
    request.mutable_room()->set_id("ok-room");
    request.mutable_room()->set_sk_json(room_json(files[0]));
    v1::LayoutRoomResponse response;
    grpc::Status s = stub->LayoutRoom(&context, request, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_GT(response.layout().objects_size(), 0);
    EXPECT_FALSE(response.sk_json().empty());
  }
  {  // One job: good (alone in a message), then malformed, oversize and good in one batch. Each
     // bad room gets its own error event; the rooms around it go on.
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("mixed");
    ASSERT_TRUE(writer->Write(options));
    auto fill = [](v1::SubmitRoom* room, const std::string& id, const std::string& json) {
      room->mutable_room()->set_id(id);
      room->mutable_room()->set_sk_json(json);
      room->set_file(id + ".json");
    };
    v1::SubmitJobRequest single;
    fill(single.mutable_room(), "good-a", room_json(files[0]));
    ASSERT_TRUE(writer->Write(single));
    v1::SubmitJobRequest rooms;
    fill(rooms.mutable_rooms()->add_rooms(), "malformed",
         "{\"id\": \"malformed\", \"objList\": []}");
    fill(rooms.mutable_rooms()->add_rooms(), "oversize", std::string(5 << 20, ' '));
    fill(rooms.mutable_rooms()->add_rooms(), "good-b", room_json(files[1]));
    ASSERT_TRUE(writer->Write(rooms));
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(response.rooms_accepted(), 4);

    grpc::ClientContext events_context;
    v1::StreamJobEventsRequest events;
    events.set_job_id("mixed");
    auto reader = stub->StreamJobEvents(&events_context, events);
    std::map<std::string, v1::RoomResult> results;
    bool summary = false;
    v1::JobEventBatch batch;
    while (reader->Read(&batch)) {
      for (const v1::JobEvent& e : batch.events()) {
        if (e.has_room()) results[e.room().file()] = e.room();
        summary |= e.has_summary();
      }
    }
    EXPECT_TRUE(reader->Finish().ok());
    EXPECT_TRUE(summary);
    ASSERT_EQ(results.size(), 4u);
    EXPECT_FALSE(results["good-a.json"].has_error()) << results["good-a.json"].error().message();
    EXPECT_FALSE(results["good-b.json"].has_error()) << results["good-b.json"].error().message();
    EXPECT_EQ(results["malformed.json"].error().code(),
              static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
    EXPECT_THAT(results["malformed.json"].error().message(), HasSubstr("malformed"));
    EXPECT_THAT(results["malformed.json"].error().message(), HasSubstr("roomShape"));
    EXPECT_EQ(results["oversize.json"].error().code(),
              static_cast<int>(grpc::StatusCode::RESOURCE_EXHAUSTED));
  }
  StopCluster();
}

// The results of a job read from its event stream from the start: room results by room index,
// duplicates counted, and whether the summary came.
struct JobResults {
  std::map<int, std::vector<v1::RoomResult>> rooms;
  bool summary = false;
};
JobResults ReadJobResults(v1::LayoutService::Stub* stub, const std::string& job) {
  JobResults out;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::StreamJobEventsRequest request;
  request.set_job_id(job);
  auto reader = stub->StreamJobEvents(&context, request);
  v1::JobEventBatch batch;
  while (reader->Read(&batch)) {
    for (const v1::JobEvent& e : batch.events()) {
      if (e.has_room()) out.rooms[e.room().room_index()].push_back(e.room());
      out.summary |= e.has_summary();
    }
  }
  EXPECT_TRUE(reader->Finish().ok());
  return out;
}

v1::JobStatus GetJobStatus(v1::LayoutService::Stub* stub, const std::string& job) {
  grpc::ClientContext context;
  v1::GetJobRequest request;
  request.set_job_id(job);
  v1::JobStatus status;
  grpc::Status s = stub->GetJob(&context, request, &status);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return status;
}

// The rooms a job has received; -1 while the job does not exist yet (a poll may run before the
// coordinator has read the submission's options).
int RoomsReceived(v1::LayoutService::Stub* stub, const std::string& job) {
  grpc::ClientContext context;
  v1::GetJobRequest request;
  request.set_job_id(job);
  v1::JobStatus status;
  return stub->GetJob(&context, request, &status).ok() ? status.rooms_received() : -1;
}

// One object id with an invalid UTF-8 byte in one room of a RoomBatch: that room alone gets an
// INVALID_ARGUMENT naming it; the batch's other rooms and the job go on (before, the whole batch
// failed to parse and was taken as the end of the stream: job DONE, rooms silently lost).
TEST_F(ClusterTest, InvalidUtf8InOneRoomIsThatRoomsErrorAndTheBatchGoesOn) {
  Prepare(300, 6);
  const int port = StartCoordinator();
  ASSERT_GT(port, 0);
  StartWorkers(1, port);
  absl::StatusOr<coordinator::Dataset> dataset = coordinator::ReadDataset(in_);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  std::vector<v1::SubmitRoom> rooms = coordinator::DatasetRooms(*dataset, false);
  ASSERT_EQ(rooms.size(), 6u);
  ASSERT_GT(rooms[2].room().objects_size(), 0);
  rooms[2].mutable_room()->mutable_objects(0)->set_id("chair\xff");
  auto stub = v1::LayoutService::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::SubmitJobResponse response;
  auto writer = stub->SubmitJob(&context, &response);
  v1::SubmitJobRequest options;
  options.mutable_options()->set_job_id("utf8");
  ASSERT_TRUE(writer->Write(options));
  v1::SubmitJobRequest batch;
  for (int i = 0; i < 4; ++i) *batch.mutable_rooms()->add_rooms() = rooms[i];
  ASSERT_TRUE(writer->Write(batch));
  v1::SubmitJobRequest rest;
  for (int i = 4; i < 6; ++i) *rest.mutable_rooms()->add_rooms() = rooms[i];
  ASSERT_TRUE(writer->Write(rest));
  writer->WritesDone();
  grpc::Status s = writer->Finish();
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.rooms_accepted(), 6);

  const JobResults results = ReadJobResults(stub.get(), "utf8");
  EXPECT_TRUE(results.summary);
  ASSERT_EQ(results.rooms.size(), 6u);
  for (const auto& [index, got] : results.rooms) {
    ASSERT_EQ(got.size(), 1u) << index;
    if (index == 2) {
      EXPECT_EQ(got[0].error().code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
      EXPECT_THAT(got[0].error().message(), HasSubstr(rooms[2].room().id()));
      EXPECT_THAT(got[0].error().message(), HasSubstr("UTF-8"));
    } else {
      EXPECT_FALSE(got[0].has_error()) << got[0].error().message();
    }
  }
  StopCluster();
}

// The coordinator killed while a job's rooms are still being submitted: after the restart the job
// is not DONE with the rooms that reached it (it was never sealed); the client resumes the
// submission, resending some rooms it is unsure of: each room is one room, and all are laid out.
TEST_F(ClusterTest, UnsealedJobIsNeverDoneAfterRestartAndItsSubmissionResumes) {
  Prepare(300, 30);
  const int port = StartCoordinator(0, {"--shard-size", "2"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  absl::StatusOr<coordinator::Dataset> dataset = coordinator::ReadDataset(in_);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const std::vector<v1::SubmitRoom> rooms = coordinator::DatasetRooms(*dataset, false);
  ASSERT_EQ(rooms.size(), 30u);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  {
    auto stub =
        v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("cut");
    options.mutable_options()->set_seed(7);
    ASSERT_TRUE(writer->Write(options));
    for (int i = 0; i < 12; ++i) {
      v1::SubmitJobRequest one;
      *one.mutable_room() = rooms[i];
      one.mutable_room()->set_index(i);
      ASSERT_TRUE(writer->Write(one));
    }
    // Wait until the coordinator has the 12 rooms, then kill it mid-submission.
    for (int tries = 0; tries < 200 && RoomsReceived(stub.get(), "cut") < 12; ++tries) {
      absl::SleepFor(absl::Milliseconds(50));
    }
    ASSERT_EQ(GetJobStatus(stub.get(), "cut").rooms_received(), 12);
    coordinator_->Signal(SIGKILL);
    coordinator_->Wait();
    writer->WritesDone();
    EXPECT_FALSE(writer->Finish().ok());
  }
  ASSERT_EQ(StartCoordinator(port, {"--shard-size", "2"}), port);
  auto stub =
      v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  // Its 12 rooms are laid out, but the job is not DONE: the rest was never sent.
  v1::JobStatus status;
  for (int tries = 0; tries < 400; ++tries) {
    status = GetJobStatus(stub.get(), "cut");
    if (status.progress().units_done() + status.progress().units_failed() >= 12) break;
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(status.progress().units_done(), 12);
  absl::SleepFor(absl::Milliseconds(500));
  status = GetJobStatus(stub.get(), "cut");
  EXPECT_NE(status.state(), v1::JOB_DONE);
  EXPECT_FALSE(status.sealed());
  EXPECT_EQ(status.rooms_received(), 12);
  EXPECT_THAT(status.message(), HasSubstr("resume"));

  {  // Resume from room 8 (the client is unsure of 8..11): they count once.
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("cut");
    options.mutable_options()->set_resume(true);
    ASSERT_TRUE(writer->Write(options));
    v1::SubmitJobRequest batch;
    for (int i = 8; i < 30; ++i) {
      v1::SubmitRoom* room = batch.mutable_rooms()->add_rooms();
      *room = rooms[i];
      room->set_index(i);
    }
    ASSERT_TRUE(writer->Write(batch));
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(response.rooms_accepted(), 18);
  }
  {  // A second resume of a finished submission is refused.
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("cut");
    options.mutable_options()->set_resume(true);
    writer->Write(options);
    writer->WritesDone();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  }
  const JobResults results = ReadJobResults(stub.get(), "cut");
  EXPECT_TRUE(results.summary);
  ASSERT_EQ(results.rooms.size(), 30u);
  for (const auto& [index, got] : results.rooms) {
    ASSERT_EQ(got.size(), 1u) << index;
    EXPECT_FALSE(got[0].has_error()) << got[0].error().message();
    EXPECT_EQ(got[0].room_id(), rooms[static_cast<size_t>(index)].room().id());
  }
  EXPECT_EQ(GetJobStatus(stub.get(), "cut").state(), v1::JOB_DONE);
  StopCluster();
}

// The same cut, finished by `hyperlayout submit --job`: it sees the submission did not finish and
// sends the rest; every room once, with the bytes `hyperlayout layout` writes.
TEST_F(ClusterTest, SubmitWithJobFinishesACutSubmission) {
  Prepare(300, 24);
  int port = StartCoordinator(0, {"--shard-size", "2"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  absl::StatusOr<coordinator::Dataset> dataset = coordinator::ReadDataset(in_);
  ASSERT_TRUE(dataset.ok()) << dataset.status();
  const std::vector<v1::SubmitRoom> rooms = coordinator::DatasetRooms(*dataset, false);
  ASSERT_EQ(rooms.size(), 24u);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  {
    auto stub =
        v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    v1::SubmitJobResponse response;
    auto writer = stub->SubmitJob(&context, &response);
    v1::SubmitJobRequest options;
    options.mutable_options()->set_job_id("cut2");
    options.mutable_options()->set_seed(7);
    ASSERT_TRUE(writer->Write(options));
    v1::SubmitJobRequest batch;
    for (int i = 0; i < 9; ++i) *batch.mutable_rooms()->add_rooms() = rooms[i];
    ASSERT_TRUE(writer->Write(batch));
    for (int tries = 0; tries < 200 && RoomsReceived(stub.get(), "cut2") < 9; ++tries) {
      absl::SleepFor(absl::Milliseconds(50));
    }
    ASSERT_EQ(GetJobStatus(stub.get(), "cut2").rooms_received(), 9);
    coordinator_->Signal(SIGKILL);
    coordinator_->Wait();
    writer->WritesDone();
    EXPECT_FALSE(writer->Finish().ok());
  }
  ASSERT_EQ(StartCoordinator(port, {"--shard-size", "2"}), port);
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {"--job", "cut2"}, "submit");
  ASSERT_EQ(submit->Wait(absl::Seconds(60)), 0) << submit->Stderr();
  EXPECT_THAT(submit->Stderr(), HasSubstr("sending the rooms from 9"));
  auto received = ParseReceived(submit->Stdout());
  ExpectEveryUnitOnce(received, 24, true);
  StopCluster();
  const std::map<std::string, std::string> cluster = LayoutsWithoutTiming(out);
  const std::map<std::string, std::string> single = LayoutsWithoutTiming(SingleProcessLayouts({}));
  ASSERT_EQ(cluster.size(), 24u);
  EXPECT_EQ(cluster, single);
}

// A server-side dataset: each unreadable file is an error result naming it, the good rooms go
// on; a dataset of no room is an error, not a job that succeeds.
TEST_F(ClusterTest, ServerSideDatasetReportsEachBadFileAndNoRoomsIsAnError) {
  Prepare(300, 3);
  WriteFileText(in_ + "/broken.json", "{\"rooms\": [");
  WriteFileText(in_ + "/empty.json", "{\"rooms\": []}");
  const int port = StartCoordinator(0, {"--data-root", dir_});
  ASSERT_GT(port, 0);
  StartWorkers(1, port);
  auto stub = v1::LayoutService::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  auto submit = [&](const std::string& job, const std::string& path) {
    return SubmitServerSide(stub.get(), job, path);
  };
  grpc::Status s = submit("dataset", in_);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const JobResults results = ReadJobResults(stub.get(), "dataset");
  EXPECT_TRUE(results.summary);
  ASSERT_EQ(results.rooms.size(), 5u);  // 3 rooms, 2 bad files
  std::map<std::string, v1::RoomResult> bad;
  int ok = 0;
  for (const auto& [index, got] : results.rooms) {
    ASSERT_EQ(got.size(), 1u);
    if (got[0].has_error()) {
      bad[got[0].file()] = got[0];
    } else {
      ++ok;
    }
  }
  EXPECT_EQ(ok, 3);
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_THAT(bad["broken.json"].error().message(), HasSubstr("broken.json"));
  EXPECT_THAT(bad["empty.json"].error().message(), HasSubstr("empty.json"));

  const std::string none = dir_ + "/none";
  fs::create_directories(none);
  s = submit("nothing", none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  StopCluster();
}

// `corpus --format jsonl` then a server-side submission of its rooms.jsonl (with an empty and a
// broken line appended): every room's layout arrives exactly once, in line order, named by its
// line; the broken line is one error result naming its line.
TEST_F(ClusterTest, ServerSideJsonLinesDatasetLaysOutEveryRoomOnce) {
  Prepare(300, 1);
  const std::string corpus_dir = dir_ + "/jsonl";
  Child corpus(
      {"corpus", "--rooms", "150", "--seed", "9", "--format", "jsonl", "--out", corpus_dir},
      dir_ + "/corpus");
  ASSERT_EQ(corpus.Wait(absl::Seconds(60)), 0) << corpus.Stderr();
  ASSERT_FALSE(fs::exists(corpus_dir + "/rooms"));
  const std::string jsonl = corpus_dir + "/rooms.jsonl";
  std::ofstream(jsonl, std::ios::app) << "\n{\"rooms\": [\n";
  const int port = StartCoordinator(0, {"--data-root", dir_});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  auto stub = v1::LayoutService::NewStub(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  grpc::Status s = SubmitServerSide(stub.get(), "jsonl", "jsonl/rooms.jsonl");
  ASSERT_TRUE(s.ok()) << s.error_message();
  const JobResults results = ReadJobResults(stub.get(), "jsonl");
  EXPECT_TRUE(results.summary);
  ASSERT_EQ(results.rooms.size(), 151u);  // 150 rooms, 1 broken line
  std::map<std::string, int> seen;        // room id -> results
  for (const auto& [index, got] : results.rooms) {
    ASSERT_EQ(got.size(), 1u) << index;
    if (index == 150) {
      EXPECT_EQ(got[0].file(), "rooms.jsonl.line152.json");
      EXPECT_THAT(got[0].error().message(), HasSubstr("rooms.jsonl.line152.json"));
      continue;
    }
    EXPECT_FALSE(got[0].has_error()) << got[0].error().message();
    EXPECT_EQ(got[0].file(), absl::StrCat("rooms.jsonl.line", index + 1, ".json"));
    ++seen[got[0].room_id()];
  }
  absl::StatusOr<corpus::Corpus> written = corpus::ReadCorpus(corpus_dir);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_EQ(written->rooms.size(), 150u);
  for (const scene::Room& room : written->rooms) EXPECT_EQ(seen[room.id], 1) << room.id;
  EXPECT_EQ(seen.size(), 150u);
  StopCluster();
}

// A server-side dataset whose reading a coordinator restart cuts: the job keeps the rooms it has
// and stays unsealed; resumed with its own dataset_path (and only with it), the dataset is read
// again from the start and the rooms the job has are skipped, so every room and the one broken
// line arrive exactly once, in line order.
TEST_F(ClusterTest, ServerSideDatasetCutByRestartIsResumedWithEveryRoomOnce) {
  Prepare(300, 1);
  const std::string corpus_dir = dir_ + "/jsonl";
  Child corpus(
      {"corpus", "--rooms", "150", "--seed", "9", "--format", "jsonl", "--out", corpus_dir},
      dir_ + "/corpus");
  ASSERT_EQ(corpus.Wait(absl::Seconds(60)), 0) << corpus.Stderr();
  std::vector<std::string> lines;
  {
    std::ifstream in(corpus_dir + "/rooms.jsonl");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 150u);
  // 30 copies of the corpus (the room ids repeat across lines, which a job allows), and a broken
  // document as line 100.
  constexpr int kRooms = 150 * 30;
  constexpr int kBrokenLine = 100;
  {
    std::ofstream out(dir_ + "/big.jsonl", std::ios::binary | std::ios::trunc);
    for (int i = 0; i < kRooms; ++i) {
      if (i + 1 == kBrokenLine) out << "{\"rooms\": [\n";
      out << lines[static_cast<size_t>(i) % lines.size()] << "\n";
    }
  }
  // No worker yet: the rooms only pile up in the journal while the coordinator reads them.
  const int port = StartCoordinator(0, {"--data-root", dir_});
  ASSERT_GT(port, 0);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  auto stub =
      v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  grpc::Status first;
  std::thread submitting([&] { first = SubmitServerSide(stub.get(), "cut", "big.jsonl"); });
  int seen = -1;
  for (int tries = 0; tries < 4000 && seen < 256; ++tries) {
    seen = RoomsReceived(stub.get(), "cut");
    absl::SleepFor(absl::Milliseconds(2));
  }
  ASSERT_GE(seen, 256);
  coordinator_->Signal(SIGKILL);
  coordinator_->Wait();
  submitting.join();
  EXPECT_FALSE(first.ok());

  ASSERT_EQ(StartCoordinator(port, {"--data-root", dir_}), port);
  stub =
      v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  const v1::JobStatus cut = GetJobStatus(stub.get(), "cut");
  EXPECT_FALSE(cut.sealed());
  EXPECT_NE(cut.state(), v1::JOB_DONE);
  EXPECT_GE(cut.rooms_received(), 256);
  ASSERT_LT(cut.rooms_received(), kRooms) << "the read finished before the restart";
  EXPECT_THAT(cut.message(), HasSubstr("resume"));

  // Resumed with another dataset, or as a stream of its own rooms: refused, nothing read.
  grpc::Status s = SubmitServerSide(stub.get(), "cut", "jsonl/rooms.jsonl", true);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_THAT(s.error_message(), HasSubstr("big.jsonl"));
  s = SubmitServerSide(stub.get(), "cut", "", true);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_EQ(GetJobStatus(stub.get(), "cut").rooms_received(), cut.rooms_received());

  v1::SubmitJobResponse response;
  s = SubmitServerSide(stub.get(), "cut", "big.jsonl", true, &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.rooms_accepted(), kRooms + 1 - cut.rooms_received());
  StartWorkers(2, port);
  const JobResults results = ReadJobResults(stub.get(), "cut");
  EXPECT_TRUE(results.summary);
  ASSERT_EQ(results.rooms.size(), static_cast<size_t>(kRooms + 1));
  for (const auto& [index, got] : results.rooms) {
    ASSERT_EQ(got.size(), 1u) << index;
    if (index == kRooms) {  // the broken line's error follows the rooms
      EXPECT_EQ(got[0].file(), absl::StrCat("big.jsonl.line", kBrokenLine, ".json"));
      EXPECT_TRUE(got[0].has_error());
      continue;
    }
    const int line = index + 1 < kBrokenLine ? index + 1 : index + 2;
    EXPECT_FALSE(got[0].has_error()) << got[0].error().message();
    ASSERT_EQ(got[0].file(), absl::StrCat("big.jsonl.line", line, ".json")) << index;
  }
  EXPECT_EQ(GetJobStatus(stub.get(), "cut").state(), v1::JOB_DONE);
  StopCluster();
}

// The same cut under `hyperlayout submit --server-side`: the client sees the submission did not
// finish, resumes it with the dataset's path, and receives every room once.
TEST_F(ClusterTest, SubmitServerSideResumesADatasetCutByARestart) {
  Prepare(300, 300);
  // 3,000 files: ten copies of each room under new ids.
  const std::string in = dir_ + "/big";
  fs::create_directories(in);
  for (const fs::directory_entry& entry : fs::directory_iterator(in_)) {
    const std::string text = ReadFile(entry.path().string());
    const std::string id = entry.path().stem().string();
    for (int copy = 0; copy < 10; ++copy) {
      const std::string new_id = absl::StrCat(id, "-c", copy);
      WriteFileText(absl::StrCat(in, "/", new_id, ".json"),
                    absl::StrReplaceAll(
                        text, {{absl::StrCat("\"", id, "\""), absl::StrCat("\"", new_id, "\"")}}));
    }
  }
  const int port = StartCoordinator(0, {"--data-root", dir_});
  ASSERT_GT(port, 0);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  auto submit = std::make_unique<Child>(
      std::vector<std::string>{"submit", "--coordinator", target, "--in", in, "--out",
                               dir_ + "/out", "--server-side", "--job-id", "cutcli", "--seed", "7",
                               "--print-events", "--no-previews"},
      dir_ + "/submit");
  auto stub =
      v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  int seen = -1;
  for (int tries = 0; tries < 4000 && seen < 128; ++tries) {
    seen = RoomsReceived(stub.get(), "cutcli");
    absl::SleepFor(absl::Milliseconds(2));
  }
  ASSERT_GE(seen, 128) << submit->Stderr();
  coordinator_->Signal(SIGKILL);
  coordinator_->Wait();
  ASSERT_EQ(StartCoordinator(port, {"--data-root", dir_}), port);
  StartWorkers(2, port);
  ASSERT_EQ(submit->Wait(absl::Seconds(120)), 0) << submit->Stderr();
  EXPECT_THAT(submit->Stderr(), HasSubstr("the coordinator reads the rooms from"));
  ExpectEveryUnitOnce(ParseReceived(submit->Stdout()), 3000, true);
  StopCluster();
}

// `submit` on a folder where one file has two rooms of one id and another a 5,000-character room
// id: the run does not abort; the duplicate file is a per-file error, every other file is written,
// and stats.json too.
TEST_F(ClusterTest, SubmitGoesOnPastDuplicateAndLongRoomIds) {
  Prepare(300, 4);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(in_)) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 4u);
  // The first file with its rooms array twice over (so two rooms of one id) as dup.json; the
  // second file's room id (its file stem) made 5,000 characters long, as long.json.
  const std::string first = ReadFile(files[0]);
  const size_t open = first.find('[', first.find("\"rooms\""));
  ASSERT_NE(open, std::string::npos);
  size_t close = open;
  for (int depth = 0; close < first.size(); ++close) {
    if (first[close] == '[') ++depth;
    if (first[close] == ']' && --depth == 0) break;
  }
  ASSERT_LT(close, first.size());
  const std::string inner = first.substr(open + 1, close - open - 1);
  WriteFileText(in_ + "/dup.json",
                first.substr(0, open + 1) + inner + "," + inner + first.substr(close));
  const std::string stem = fs::path(files[1]).stem().string();
  const std::string second = absl::StrReplaceAll(
      ReadFile(files[1]),
      {{"\"id\":\"" + stem + "\"", "\"id\":\"" + std::string(5000, 'y') + "\""}});
  ASSERT_NE(second, ReadFile(files[1]));
  WriteFileText(in_ + "/long.json", second);
  const int port = StartCoordinator();
  ASSERT_GT(port, 0);
  StartWorkers(1, port);
  const std::string out = dir_ + "/cluster";
  auto submit = Submit(port, out, {}, "submit");
  EXPECT_EQ(submit->Wait(absl::Seconds(60)), 2) << submit->Stderr();  // some room failed
  EXPECT_THAT(submit->Stderr(), HasSubstr("dup.json"));
  const std::map<std::string, std::string> written = LayoutsWithoutTiming(out);
  EXPECT_EQ(written.size(), 5u);  // 4 corpus files and long.json; not dup.json
  EXPECT_EQ(written.count("long.json"), 1u);
  EXPECT_TRUE(fs::exists(out + "/stats.json"));
  StopCluster();
}

// A client reads a JSON-lines input of 5,000 tiny rooms a line at a time while their results
// arrive: every room's result comes once, the broken line is its own error naming the line, every
// room's file is written, and the client never holds more rooms than its window.
TEST_F(ClusterTest, SubmitStreamsAJsonLinesInputThroughAWindowOfRooms) {
  Prepare(300, 1);
  constexpr int kRooms = 5000;
  constexpr int kBadLine = 2501;
  constexpr int kWindow = 100;
  const std::string jsonl = dir_ + "/tiny.jsonl";
  {
    std::ofstream out(jsonl, std::ios::binary | std::ios::trunc);
    for (int line = 1, room = 0; line <= kRooms + 1; ++line) {
      if (line == kBadLine) {
        out << "{\"rooms\": [\n";
        continue;
      }
      out << formats::WriteSkDocument({::hl::testing::RectRoom(absl::StrCat("tiny", room++), 3, 4)},
                                      scene::ModelCatalog(), "test");
    }
  }
  const int port = StartCoordinator();
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  absl::StatusOr<std::unique_ptr<coordinator::JobInput>> input = coordinator::OpenPathInput(jsonl);
  ASSERT_TRUE(input.ok()) << input.status();
  coordinator::JobClientOptions options;
  options.job.set_seed(7);
  options.window_rooms = kWindow;
  options.out_dir = dir_ + "/out";
  options.previews = false;
  std::map<int, int> results;  // submission index -> results received
  options.on_room = [&results](const v1::JobEvent& event) { ++results[event.room().room_index()]; };
  absl::StatusOr<coordinator::JobClientReport> report = coordinator::RunJobClient(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()),
      **input, nullptr, options);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->summary.state(), v1::JOB_DONE);
  EXPECT_EQ(report->received, kRooms);
  ASSERT_EQ(results.size(), static_cast<size_t>(kRooms));
  for (const auto& [index, n] : results) EXPECT_EQ(n, 1) << index;
  EXPECT_EQ(results.begin()->first, 0);
  EXPECT_EQ(results.rbegin()->first, kRooms - 1);
  EXPECT_GT(report->max_rooms_held, 0);
  EXPECT_LE(report->max_rooms_held, kWindow);
  EXPECT_LT(report->max_rooms_held, kRooms);
  // Rooms go in batches, also while the window is full (it is refilled a quarter at a time), not
  // one message per result that frees a room.
  EXPECT_GT(report->room_batches_sent, 0);
  EXPECT_LE(report->room_batches_sent, kRooms / 10);
  ASSERT_EQ(report->records.size(), static_cast<size_t>(kRooms + 1));
  const layout::RoomRecord& bad = report->records[kBadLine - 1];
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.file, "tiny.jsonl.line2501.json");
  EXPECT_THAT(bad.error, HasSubstr("tiny.jsonl.line2501.json"));
  int ok = 0;
  for (const layout::RoomRecord& r : report->records) ok += r.ok ? 1 : 0;
  EXPECT_EQ(ok, kRooms);
  EXPECT_EQ(report->records[kBadLine].room_id, absl::StrCat("tiny", kBadLine - 1));
  EXPECT_EQ(LayoutsWithoutTiming(options.out_dir).size(), static_cast<size_t>(kRooms));

  // Re-attached to the finished job, a client gets every result at once, before it has read most
  // documents: each waits for its document, and every file is written again.
  coordinator::JobClientOptions again = options;
  again.job_id = report->job_id;
  again.out_dir = dir_ + "/again";
  results.clear();
  absl::StatusOr<coordinator::JobClientReport> reattached = coordinator::RunJobClient(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()),
      **input, nullptr, again);
  ASSERT_TRUE(reattached.ok()) << reattached.status();
  EXPECT_EQ(reattached->received, kRooms);
  EXPECT_EQ(results.size(), static_cast<size_t>(kRooms));
  int ok_again = 0;
  for (const layout::RoomRecord& r : reattached->records) ok_again += r.ok ? 1 : 0;
  EXPECT_EQ(ok_again, kRooms);
  EXPECT_EQ(LayoutsWithoutTiming(again.out_dir), LayoutsWithoutTiming(options.out_dir));
  StopCluster();
}

// `submit` with a small window through a coordinator restart: the submission is held back by the
// window when the coordinator goes, and the client resumes it by reading its input again from the
// start; every unit comes once, and the client held at most its window.
TEST_F(ClusterTest, WindowedSubmitResumesThroughACoordinatorRestart) {
  Prepare(300, 150);
  const int port = StartCoordinator(0, {"--shard-size", "2"});
  ASSERT_GT(port, 0);
  StartWorkers(2, port);
  const std::string out = dir_ + "/cluster";
  auto submit =
      Submit(port, out, {"--layouts-per-room", "2", "--window-rooms", "32", "--json"}, "submit");
  ASSERT_TRUE(WaitForResults(submit->stdout_path(), 30)) << submit->Stderr();
  coordinator_->Signal(SIGKILL);
  coordinator_->Wait();
  ASSERT_EQ(StartCoordinator(port, {"--shard-size", "2"}), port);
  ASSERT_EQ(submit->Wait(absl::Seconds(120)), 0) << submit->Stderr();
  EXPECT_THAT(submit->Stderr(), HasSubstr("sending the rooms from"));
  const auto received = ParseReceived(submit->Stdout());
  ExpectEveryUnitOnce(received, 300, false);
  const int64_t held = NumberAfter(submit->Stdout(), "\"max_rooms_held\":(\\d+)");
  EXPECT_GT(held, 0);
  EXPECT_LE(held, 32);
  EXPECT_EQ(LayoutsWithoutTiming(out).size(), 300u);
  StopCluster();
}

// A submission waiting on a full window sends nothing for longer than the coordinator's idle
// timeout (there is no worker yet): its empty batches keep it open, and once workers come every
// room is laid out once.
TEST_F(ClusterTest, SubmissionWaitingOnAFullWindowIsNotCutAsIdle) {
  Prepare(300, 40);
  const int port = StartCoordinator(0, {"--submission-idle-timeout-s", "1"});
  ASSERT_GT(port, 0);
  absl::StatusOr<std::unique_ptr<coordinator::JobInput>> input = coordinator::OpenPathInput(in_);
  ASSERT_TRUE(input.ok()) << input.status();
  coordinator::JobClientOptions options;
  options.job.set_job_id("idle");
  options.job.set_seed(7);
  options.window_rooms = 32;
  options.submission_keepalive = absl::Milliseconds(100);
  const std::string target = absl::StrCat("127.0.0.1:", port);
  absl::StatusOr<coordinator::JobClientReport> report = absl::UnknownError("not run");
  std::thread client([&] {
    report = coordinator::RunJobClient(
        grpc::CreateChannel(target, grpc::InsecureChannelCredentials()), **input, nullptr, options);
  });
  auto stub =
      v1::LayoutService::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  for (int tries = 0; tries < 200 && RoomsReceived(stub.get(), "idle") < 32; ++tries) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(RoomsReceived(stub.get(), "idle"), 32);  // the window holds the rest back
  absl::SleepFor(absl::Seconds(3));                  // three idle timeouts
  EXPECT_EQ(GetJobStatus(stub.get(), "idle").message(), "");
  StartWorkers(2, port);
  client.join();
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_EQ(report->summary.state(), v1::JOB_DONE);
  EXPECT_EQ(report->received, 40);
  EXPECT_LE(report->max_rooms_held, 32);
  int ok = 0;
  for (const layout::RoomRecord& r : report->records) ok += r.ok ? 1 : 0;
  EXPECT_EQ(ok, 40);
  StopCluster();
}

}  // namespace
}  // namespace hl::cluster_test
