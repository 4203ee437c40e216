// The worker's credit logic (never more than slots + prefetch tasks held), its task runner against
// the engine, and its reconnection when the coordinator's stream breaks.
#include "worker/worker.h"

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "codec/codec.h"
#include "core/base/mutex.h"
#include "core/layout/engine.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "hyperlayout/v1/worker.grpc.pb.h"
#include "store/prior_store.h"
#include "tests/testing/scene_builders.h"
#include "worker/credit_window.h"
#include "worker/task_runner.h"

namespace hl::worker {
namespace {

namespace v1 = ::hyperlayout::v1;

TEST(CreditWindowTest, GrantsSlotsPlusPrefetchAndRefusesBeyond) {
  CreditWindow window(2, 1);
  EXPECT_EQ(window.Reset(), 3);
  EXPECT_TRUE(window.Accept());
  EXPECT_TRUE(window.Accept());
  EXPECT_TRUE(window.Accept());
  EXPECT_FALSE(window.Accept());
  EXPECT_EQ(window.held(), 3);
  EXPECT_EQ(window.Release(), 1);
  EXPECT_TRUE(window.Accept());
  EXPECT_FALSE(window.Accept());
}

TEST(CreditWindowTest, ReleaseWithoutTasksGrantsNothingAndResetForgetsHeldTasks) {
  CreditWindow window(1, 0);
  EXPECT_EQ(window.Release(), 0);
  EXPECT_TRUE(window.Accept());
  EXPECT_EQ(window.Reset(), 1);  // a new connection: tasks of the old one do not count
  EXPECT_EQ(window.held(), 0);
  EXPECT_TRUE(window.Accept());
}

// A room with one table on a 4 m x 3 m floor.
scene::Room SmallRoom() {
  scene::Room room = ::hl::testing::RectRoom("tiny", 4, 3);
  room.objects.push_back(::hl::testing::MakeObject("tiny_0", "table-1", 2, 1.5));
  return room;
}

// A room as shard units carry it: a serialized v1::Room.
std::string Encoded(const scene::Room& room) {
  v1::Room proto;
  codec::RoomToProto(room, &proto);
  return proto.SerializeAsString();
}

std::unique_ptr<store::PriorStore> StoreWithTable() {
  auto store = store::NewMemoryStore();
  store::StoreMeta meta;
  meta.version = 1;
  EXPECT_TRUE(store->PutMeta(meta).ok());
  const scene::Model table = ::hl::testing::MakeModel("table-1", "table", {1.2, 0.75, 0.8},
                                                      scene::Tier::kFloor, /*dominant=*/true);
  EXPECT_TRUE(store->PutModel(table).ok());
  return store;
}

TEST(TaskRunnerTest, ShardUnitsGetTheEnginesLayout) {
  auto store = StoreWithTable();
  LocalPriorAccess access(store.get(), store.get());
  v1::Task task;
  task.set_task_id(4);
  auto* unit = task.mutable_shard()->add_units();
  unit->set_unit(3);
  unit->set_layout_index(0);
  unit->set_seed(99);
  unit->set_room(Encoded(SmallRoom()));
  v1::TaskResult result = RunTask(task, access, {});
  ASSERT_EQ(result.units_size(), 1);
  EXPECT_EQ(result.units(0).unit(), 3);
  ASSERT_TRUE(result.units(0).has_layout()) << result.units(0).error().message();

  absl::StatusOr<layout::LayoutOutcome> direct = layout::LayoutRoom(SmallRoom(), *store, {}, 99);
  ASSERT_TRUE(direct.ok());
  v1::RoomLayout expected;
  codec::RoomLayoutToProto(direct->layout, &expected);
  // Same layout bit for bit, timing aside.
  v1::RoomLayout got = result.units(0).layout();
  expected.mutable_stats()->clear_grouping_us();
  expected.mutable_stats()->clear_prior_fetch_us();
  expected.mutable_stats()->clear_sampling_us();
  expected.mutable_stats()->clear_arranging_us();
  expected.mutable_stats()->clear_total_us();
  got.mutable_stats()->clear_grouping_us();
  got.mutable_stats()->clear_prior_fetch_us();
  got.mutable_stats()->clear_sampling_us();
  got.mutable_stats()->clear_arranging_us();
  got.mutable_stats()->clear_total_us();
  EXPECT_EQ(got.SerializeAsString(), expected.SerializeAsString());
}

TEST(TaskRunnerTest, BadRoomIsAPerUnitErrorNamingTheRoom) {
  auto store = StoreWithTable();
  LocalPriorAccess access(store.get(), store.get());
  v1::Task task;
  task.set_task_id(1);
  auto* bad = task.mutable_shard()->add_units();
  bad->set_unit(0);
  v1::Room broken;
  broken.set_id("broken");  // no shape
  bad->set_room(broken.SerializeAsString());
  auto* good = task.mutable_shard()->add_units();
  good->set_unit(1);
  good->set_room(Encoded(SmallRoom()));
  v1::TaskResult result = RunTask(task, access, {});
  ASSERT_EQ(result.units_size(), 2);
  EXPECT_EQ(result.units(0).error().code(), static_cast<int>(absl::StatusCode::kInvalidArgument));
  EXPECT_THAT(result.units(0).error().message(), ::testing::HasSubstr("broken"));
  EXPECT_TRUE(result.units(1).has_layout());
}

// A prior source whose store cannot be reached (every call UNAVAILABLE, as the remote source
// reports once its retries are spent).
class UnreachableSource final : public priors::PriorSource {
 public:
  uint64_t version() const override { return 1; }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(absl::string_view) const override {
    return Down();
  }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view) const override {
    return Down();
  }
  absl::StatusOr<std::shared_ptr<const priors::PairwisePriors>> GetPairwise(
      absl::string_view, absl::string_view) const override {
    return Down();
  }
  absl::StatusOr<std::shared_ptr<const priors::PatternChains>> GetChains(
      absl::string_view, absl::string_view) const override {
    return Down();
  }
  absl::StatusOr<std::shared_ptr<const priors::HyperRelation>> GetHyper(
      const priors::HyperKey&) const override {
    return Down();
  }
  absl::StatusOr<std::shared_ptr<const priors::WallPriors>> GetWall(
      absl::string_view) const override {
    return Down();
  }

 private:
  static absl::Status Down() {
    return absl::UnavailableError("prior store GetModel: connection refused (12 tries over 30s)");
  }
};

// An unreachable store is not the rooms' fault: the shard stops, marked as an infrastructure
// failure, with no unit answered (they go back to the queue uncharged), instead of one error per
// room.
TEST(TaskRunnerTest, UnreachableStoreReturnsTheTaskAsAnInfrastructureFailure) {
  auto store = StoreWithTable();
  UnreachableSource down;
  LocalPriorAccess access(&down, store.get());
  v1::Task task;
  task.set_task_id(2);
  for (int i = 0; i < 3; ++i) {
    auto* unit = task.mutable_shard()->add_units();
    unit->set_unit(i);
    unit->set_room(Encoded(SmallRoom()));
  }
  v1::TaskResult result = RunTask(task, access, {});
  EXPECT_TRUE(result.infrastructure());
  EXPECT_EQ(result.units_size(), 0);
  EXPECT_EQ(result.error().code(), static_cast<int>(absl::StatusCode::kUnavailable));
  EXPECT_THAT(result.error().message(), ::testing::HasSubstr("prior store"));
}

// A coordinator that ignores the credit protocol: it sends `flood` tasks at once and records what
// the worker answers.
class FloodingCoordinator final : public v1::WorkerService::Service {
 public:
  explicit FloodingCoordinator(int flood) : flood_(flood) {}

  grpc::Status Connect(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* stream) override {
    v1::WorkerMessage message;
    if (!stream->Read(&message) || !message.has_hello()) return grpc::Status::CANCELLED;
    {
      hl::base::MutexLock lock(&mu_);
      ++connections_;
      initial_credits_ = message.credits();
    }
    v1::CoordinatorMessage down;
    down.mutable_welcome()->set_heartbeat_interval_ms(50);
    for (int i = 0; i < flood_; ++i) down.add_tasks()->set_task_id(next_id_++);
    for (auto& t : *down.mutable_tasks()) {
      if (shard_tasks_) {
        auto* unit = t.mutable_shard()->add_units();
        unit->set_room(Encoded(SmallRoom()));
      } else {
        t.mutable_noop();
      }
    }
    stream->Write(down);
    int answered_here = 0;
    while (stream->Read(&message)) {
      answered_here += message.results_size();
      hl::base::MutexLock lock(&mu_);
      credits_returned_ += message.credits();
      for (const auto& result : message.results()) {
        if (result.error().code() == static_cast<int>(absl::StatusCode::kResourceExhausted)) {
          ++refused_;
        } else {
          ++completed_;
        }
      }
      if (drop_after_first_ && answered_here == flood_) return grpc::Status::CANCELLED;
    }
    return grpc::Status::OK;
  }

  void WaitForAnswers(int n) {
    hl::base::MutexLock lock(&mu_);
    auto answered = [this, n]()
                        ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return refused_ + completed_ >= n; };
    mu_.AwaitWithTimeout(absl::Condition(&answered), absl::Seconds(10));
  }
  void WaitForConnections(int n) {
    hl::base::MutexLock lock(&mu_);
    auto connected = [this, n]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return connections_ >= n; };
    mu_.AwaitWithTimeout(absl::Condition(&connected), absl::Seconds(10));
  }

  hl::base::Mutex mu_;
  int flood_;
  uint64_t next_id_ = 1;
  int connections_ ABSL_GUARDED_BY(mu_) = 0;
  int initial_credits_ ABSL_GUARDED_BY(mu_) = 0;
  int credits_returned_ ABSL_GUARDED_BY(mu_) = 0;
  int refused_ ABSL_GUARDED_BY(mu_) = 0;
  int completed_ ABSL_GUARDED_BY(mu_) = 0;
  bool drop_after_first_ = false;
  bool shard_tasks_ = false;  // shards of one room instead of no-ops
};

// Priors from a store, each room taking `delay` first: tasks that hold their slot for a while.
class SlowAccess final : public PriorAccess {
 public:
  SlowAccess(store::PriorStore* store, absl::Duration delay) : store_(store), delay_(delay) {}
  const priors::PriorSource& source() const override { return *store_; }
  absl::Status PutHyper(const priors::HyperRelation& relation) override {
    return store_->PutHyper(relation);
  }
  v1::CacheCounters counters() const override { return {}; }
  void Prefetch(const scene::Room&) override { absl::SleepFor(delay_); }

 private:
  store::PriorStore* store_;
  absl::Duration delay_;
};

struct FakeServer {
  explicit FakeServer(grpc::Service* service) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service);
    server = builder.BuildAndStart();
  }
  ~FakeServer() {
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(200));
  }
  std::unique_ptr<grpc::Server> server;
  int port = 0;
};

WorkerOptions OptionsFor(int port, store::PriorStore* store) {
  WorkerOptions options;
  options.coordinator = "127.0.0.1:" + std::to_string(port);
  options.slots = 1;
  options.prefetch = 1;
  options.backoff_initial = absl::Milliseconds(20);
  options.backoff_max = absl::Milliseconds(100);
  options.prior_access =
      [store](std::shared_ptr<grpc::Channel>) -> absl::StatusOr<std::unique_ptr<PriorAccess>> {
    return std::unique_ptr<PriorAccess>(new LocalPriorAccess(store, store));
  };
  return options;
}

TEST(WorkerTest, RefusesTasksBeyondItsCredits) {
  auto store = StoreWithTable();
  FloodingCoordinator coordinator(/*flood=*/6);
  coordinator.shard_tasks_ = true;
  FakeServer server(&coordinator);
  ASSERT_NE(server.port, 0);
  WorkerOptions options = OptionsFor(server.port, store.get());
  options.prior_access =
      [&store](std::shared_ptr<grpc::Channel>) -> absl::StatusOr<std::unique_ptr<PriorAccess>> {
    return std::unique_ptr<PriorAccess>(new SlowAccess(store.get(), absl::Milliseconds(200)));
  };
  Worker worker(std::move(options));
  worker.Start();
  coordinator.WaitForAnswers(6);
  worker.Stop();
  hl::base::MutexLock lock(&coordinator.mu_);
  EXPECT_EQ(coordinator.initial_credits_, 2);  // 1 slot + 1 prefetch
  // Two credits: two tasks are held (each takes 200 ms), the other four come straight back
  // refused. A refusal grants no credit; each task run grants one.
  EXPECT_EQ(coordinator.refused_, 4);
  EXPECT_EQ(coordinator.completed_, 2);
  EXPECT_EQ(coordinator.refused_ + coordinator.completed_, 6);
  EXPECT_EQ(coordinator.credits_returned_, coordinator.completed_);
}

TEST(WorkerTest, ReconnectsWhenTheStreamBreaks) {
  auto store = StoreWithTable();
  FloodingCoordinator coordinator(/*flood=*/1);
  coordinator.drop_after_first_ = true;  // ends every stream once its task is answered
  FakeServer server(&coordinator);
  ASSERT_NE(server.port, 0);
  Worker worker(OptionsFor(server.port, store.get()));
  worker.Start();
  coordinator.WaitForConnections(3);
  worker.Stop();
  hl::base::MutexLock lock(&coordinator.mu_);
  EXPECT_GE(coordinator.connections_, 3);
  EXPECT_EQ(coordinator.initial_credits_, 2);  // every new stream starts with a full window
}

}  // namespace
}  // namespace hl::worker
