// The store service and RemotePriorSource over a real in-process gRPC server on a loopback port
// chosen by the OS.
#include "store/store_service.h"

#include <grpcpp/grpcpp.h>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rpc/health_service.h"
#include "rpc/reflection.h"
#include "rpc/status.h"
#include "rpc/transport.h"
#include "store/caching_prior_source.h"
#include "store/prior_store.h"
#include "tests/store/store_test_helpers.h"

namespace hl::store {
namespace {

using ::hl::store::testing::DeskChairLampModels;
using ::hl::store::testing::MakeChains;
using ::hl::store::testing::MakePairwise;
using ::hl::store::testing::MakeWall;
using ::testing::ElementsAre;

class StoreServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteBatch batch;
    batch.version = 4;
    batch.models = DeskChairLampModels();
    batch.pairwise = {MakePairwise("desk", "chair", 6, 2), MakePairwise("desk", "lamp", 3),
                      MakePairwise("desk", "bin", 2)};
    batch.chains = {MakeChains("desk", "chair")};
    batch.walls = {MakeWall("desk", 4)};
    priors::HyperRelation h;
    h.key = priors::HyperKey::Make("desk", {"lamp", "chair"});
    h.priors = {{0, 1}, {2, 0}};
    batch.hyper = {h};
    ASSERT_TRUE(store_->Write(batch).ok());
    ASSERT_TRUE(store_->PutMeta({4, "params", "digest"}).ok());

    grpc::ServerBuilder builder;
    rpc::AddReflection(builder);
    rpc::ServeHealth(builder, &health_);
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port_, 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port_),
                                   grpc::InsecureChannelCredentials());
    auto remote = RemotePriorSource::Connect(channel_);
    ASSERT_TRUE(remote.ok()) << remote.status();
    remote_ = std::move(remote).value();
  }
  void TearDown() override {
    remote_.reset();
    if (server_) server_->Shutdown();
  }

  std::unique_ptr<PriorStore> store_ = NewMemoryStore();
  StoreServiceImpl service_{store_.get()};
  rpc::HealthService health_;  // outlives server_
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<RemotePriorSource> remote_;
};

TEST_F(StoreServiceTest, RemoteReadsEveryKind) {
  EXPECT_EQ(remote_->version(), 4u);
  auto model = remote_->GetModel("desk");
  ASSERT_TRUE(model.ok() && *model) << model.status();
  EXPECT_EQ((*model)->category, "Desk");
  EXPECT_TRUE((*model)->dominant);
  auto secondaries = remote_->GetSecondaries("desk");
  ASSERT_TRUE(secondaries.ok() && *secondaries);
  EXPECT_THAT(**secondaries, ElementsAre("bin", "chair", "lamp"));
  auto pair = remote_->GetPairwise("desk", "chair");
  ASSERT_TRUE(pair.ok() && *pair);
  EXPECT_EQ((*pair)->poses, MakePairwise("desk", "chair", 6).poses);
  EXPECT_EQ((*pair)->samples_removed, 2u);
  auto chains = remote_->GetChains("desk", "chair");
  ASSERT_TRUE(chains.ok() && *chains);
  EXPECT_EQ((*chains)->chains, MakeChains("desk", "chair").chains);
  priors::HyperKey unsorted{"desk", {"lamp", "chair"}};
  auto hyper = remote_->GetHyper(unsorted);
  ASSERT_TRUE(hyper.ok() && *hyper);
  EXPECT_THAT((*hyper)->key.secondaries, ElementsAre("chair", "lamp"));
  EXPECT_EQ((*hyper)->priors.size(), 2u);
  EXPECT_EQ((*hyper)->prior_version, 4u);
  auto wall = remote_->GetWall("desk");
  ASSERT_TRUE(wall.ok() && *wall);
  EXPECT_EQ((*wall)->samples.size(), 4u);
  auto info = remote_->GetInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->meta.corpus_digest, "digest");
  EXPECT_EQ(info->models, 3u);
  EXPECT_EQ(info->pairwise, 3u);
  EXPECT_EQ(info->pairwise_samples, 11u);
  EXPECT_EQ(info->hyper, 1u);
}

// GetInfo's counts come from a scan of the whole store, which any caller could ask for in a loop:
// they are rescanned at most every 30 s, while the version and its metadata are read each time.
TEST_F(StoreServiceTest, InfoCountsAreRescannedAtMostEvery30sAndTheVersionEachTime) {
  auto first = remote_->GetInfo();
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->hyper, 1u);
  priors::HyperRelation h;
  h.key = priors::HyperKey::Make("desk", {"bin", "chair"});
  h.priors = {{0, 1}};
  WriteBatch more;
  more.version = 4;
  more.hyper = {h};
  ASSERT_TRUE(store_->Write(more).ok());
  ASSERT_TRUE(store_->PutMeta({4, "params", "digest-2"}).ok());
  auto second = remote_->GetInfo();
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->meta.corpus_digest, "digest-2");
  EXPECT_EQ(second->hyper, 1u);  // the scan of a moment ago
  EXPECT_EQ(second->pairwise, first->pairwise);
}

TEST_F(StoreServiceTest, AbsentEntriesComeBackAsNullptr) {
  auto model = remote_->GetModel("nope");
  auto pair = remote_->GetPairwise("chair", "desk");
  auto chains = remote_->GetChains("desk", "lamp");
  auto hyper = remote_->GetHyper(priors::HyperKey::Make("desk", {"bin", "lamp"}));
  auto wall = remote_->GetWall("lamp");
  ASSERT_TRUE(model.ok() && pair.ok() && chains.ok() && hyper.ok() && wall.ok());
  EXPECT_EQ(*model, nullptr);
  EXPECT_EQ(*pair, nullptr);
  EXPECT_EQ(*chains, nullptr);
  EXPECT_EQ(*hyper, nullptr);
  EXPECT_EQ(*wall, nullptr);
}

// Clients built before GetEntries call one RPC per kind; those answer as before.
TEST_F(StoreServiceTest, PerKindCallsOfOlderClientsStillAnswer) {
  namespace v1 = ::hyperlayout::v1;
  auto stub = v1::PriorStoreService::NewStub(channel_);
  auto call = [](auto method) {
    grpc::ClientContext context;
    return method(&context);
  };
  v1::GetModelRequest model_request;
  model_request.set_model_id("desk");
  v1::GetModelResponse model;
  ASSERT_TRUE(call([&](auto* c) { return stub->GetModel(c, model_request, &model); }).ok());
  EXPECT_TRUE(model.found());
  EXPECT_EQ(model.model().category(), "Desk");
  v1::GetPairRequest pair_request;
  pair_request.set_version(4);
  pair_request.set_dominant("desk");
  pair_request.set_secondary("chair");
  v1::GetPairwiseResponse pairwise;
  ASSERT_TRUE(call([&](auto* c) { return stub->GetPairwise(c, pair_request, &pairwise); }).ok());
  EXPECT_TRUE(pairwise.found());
  EXPECT_EQ(pairwise.pairwise().poses_size(), 4 * 6);
  v1::GetChainsResponse chains;
  ASSERT_TRUE(call([&](auto* c) { return stub->GetChains(c, pair_request, &chains); }).ok());
  EXPECT_TRUE(chains.found());
  v1::GetHyperRequest hyper_request;
  hyper_request.mutable_key()->set_dominant("desk");
  hyper_request.mutable_key()->add_secondaries("lamp");
  hyper_request.mutable_key()->add_secondaries("chair");
  v1::GetHyperResponse hyper;
  ASSERT_TRUE(call([&](auto* c) { return stub->GetHyper(c, hyper_request, &hyper); }).ok());
  EXPECT_TRUE(hyper.found());
  EXPECT_THAT(hyper.hyper().secondaries(), ElementsAre("chair", "lamp"));
  v1::GetWallRequest wall_request;
  wall_request.set_model_id("lamp");
  v1::GetWallResponse wall;
  ASSERT_TRUE(call([&](auto* c) { return stub->GetWall(c, wall_request, &wall); }).ok());
  EXPECT_FALSE(wall.found());
  pair_request.set_version(3);
  EXPECT_EQ(
      call([&](auto* c) { return stub->GetPairwise(c, pair_request, &pairwise); }).error_code(),
      grpc::StatusCode::FAILED_PRECONDITION);
}

TEST_F(StoreServiceTest, RoomPriorsInOneCallFeedTheCache) {
  const std::vector<std::string> room = {"desk", "chair", "chair", "lamp", "ghost"};
  const std::vector<priors::HyperKey> keys = {priors::HyperKey::Make("desk", {"chair", "lamp"})};
  auto bundle = remote_->GetRoomPriors(room, keys);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  auto local = FetchRoomPriors(*store_, room, keys);
  ASSERT_TRUE(local.ok());
  EXPECT_EQ(bundle->version, 4u);
  EXPECT_EQ(bundle->model_ids, local->model_ids);
  EXPECT_EQ(bundle->models.size(), 3u);
  EXPECT_EQ(bundle->pairwise.size(), local->pairwise.size());
  EXPECT_EQ(bundle->pairwise.size(), 2u);  // desk->bin is not in the room
  EXPECT_EQ(bundle->chains.size(), 1u);
  EXPECT_EQ(bundle->walls.size(), 1u);
  ASSERT_EQ(bundle->hyper.size(), 1u);
  EXPECT_EQ(bundle->hyper[0]->priors, local->hyper[0]->priors);

  CachingPriorSource cache(remote_.get());
  cache.Insert(*bundle);
  auto pair = cache.GetPairwise("desk", "lamp");
  auto ghost = cache.GetModel("ghost");
  auto hyper = cache.GetHyper(keys[0]);
  ASSERT_TRUE(pair.ok() && *pair && ghost.ok() && hyper.ok() && *hyper);
  EXPECT_EQ(*ghost, nullptr);
  EXPECT_EQ(cache.counters().misses, 0u);
}

TEST_F(StoreServiceTest, PutHyperThroughTheServiceLandsInTheStore) {
  priors::HyperRelation h;
  h.key = {"desk", {"lamp", "bin"}};  // unsorted: canonicalised by the store
  h.priors = {{2, 1}};
  ASSERT_TRUE(remote_->PutHyper(h).ok());
  auto stored = store_->GetHyper(priors::HyperKey::Make("desk", {"bin", "lamp"}));
  ASSERT_TRUE(stored.ok() && *stored);
  EXPECT_EQ((*stored)->prior_version, 4u);
  EXPECT_THAT((*stored)->priors[0], ElementsAre(1, 2));
  auto remote = remote_->GetHyper(h.key);
  ASSERT_TRUE(remote.ok() && *remote);
}

// A relation whose poses are not its members' (an index past a member's pairwise poses, a member
// without pairwise priors) is refused, naming what is wrong, and nothing is stored: the rooms that
// would read it are not failed by it.
TEST_F(StoreServiceTest, PutHyperRefusesIndicesPastTheMembersPairwisePoses) {
  priors::HyperRelation past;
  past.key = priors::HyperKey::Make("desk", {"bin", "lamp"});
  past.priors = {{1, 0}, {2, 1}};  // bin has 2 poses: index 2 is past them
  absl::Status status = remote_->PutHyper(past);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()),
              ::testing::AllOf(
                  ::testing::HasSubstr("desk|bin,lamp"), ::testing::HasSubstr("priors[1]"),
                  ::testing::HasSubstr("member 'bin'"), ::testing::HasSubstr("2 pairwise poses")));
  priors::HyperRelation stranger;
  stranger.key = priors::HyperKey::Make("desk", {"ghost"});
  stranger.priors = {{0}};
  status = remote_->PutHyper(stranger);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()),
              ::testing::HasSubstr("'ghost' has no pairwise priors"));
  for (const auto& key : {past.key, stranger.key}) {
    auto stored = store_->GetHyper(key);
    ASSERT_TRUE(stored.ok());
    EXPECT_EQ(*stored, nullptr) << key.Encode();
  }
}

TEST_F(StoreServiceTest, StoreErrorsKeepTheirCodeOverTheWire) {
  priors::HyperRelation bad;
  bad.key = priors::HyperKey::Make("desk", {"chair", "lamp"});
  bad.priors = {{1}};
  auto status = remote_->PutHyper(bad);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("priors"));
}

TEST_F(StoreServiceTest, ClientPinnedToAnOldVersionIsRefused) {
  ASSERT_TRUE(store_->PutMeta({5, "", ""}).ok());
  auto pair = remote_->GetPairwise("desk", "chair");
  EXPECT_EQ(pair.status().code(), absl::StatusCode::kFailedPrecondition);
  auto bundle = remote_->GetRoomPriors({"desk"});
  EXPECT_EQ(bundle.status().code(), absl::StatusCode::kFailedPrecondition);
  auto fresh = RemotePriorSource::Connect(channel_);
  ASSERT_TRUE(fresh.ok());
  EXPECT_EQ((*fresh)->version(), 5u);
  auto none = (*fresh)->GetPairwise("desk", "chair");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(*none, nullptr);  // version 5 holds nothing
}

TEST_F(StoreServiceTest, HealthServiceIsInstalled) {
  ASSERT_NE(server_->GetHealthCheckService(), nullptr);
}

TEST(GrpcStatusTest, EveryCodeMapsOneToOne) {
  for (int code = 0; code <= 16; ++code) {
    const absl::Status status(static_cast<absl::StatusCode>(code), code == 0 ? "" : "message");
    const grpc::Status wire = rpc::ToGrpcStatus(status);
    EXPECT_EQ(static_cast<int>(wire.error_code()), code);
    const absl::Status back = rpc::FromGrpcStatus(wire);
    EXPECT_EQ(back, status);
  }
  EXPECT_EQ(rpc::ToGrpcStatus(absl::DataLossError("x")).error_code(), grpc::StatusCode::DATA_LOSS);
  EXPECT_EQ(rpc::FromGrpcStatus(grpc::Status(grpc::StatusCode::UNAVAILABLE, "down")).code(),
            absl::StatusCode::kUnavailable);
}

TEST(RemotePriorSourceTest, ConnectToNothingFailsWithUnavailable) {
  // Port 1 on loopback: nothing listens there.
  auto channel = grpc::CreateChannel("127.0.0.1:1", grpc::InsecureChannelCredentials());
  RemoteOptions options;
  options.timeout = absl::Milliseconds(300);
  auto remote = RemotePriorSource::Connect(channel, options);
  ASSERT_FALSE(remote.ok());
  EXPECT_THAT(remote.status().code(), ::testing::AnyOf(absl::StatusCode::kUnavailable,
                                                       absl::StatusCode::kDeadlineExceeded));
}

}  // namespace
}  // namespace hl::store
