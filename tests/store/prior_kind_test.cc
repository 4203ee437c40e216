// A prior kind defined here and nowhere else (a trait, no change to the store, the service or the
// client) is written and read through the in-memory store, the RocksDB store and the remote
// client against a real in-process store service.
#include "store/prior_kind.h"

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "store/prior_store.h"
#include "store/rocksdb_store.h"
#include "store/store_service.h"

namespace hl::store {
namespace {

using ::testing::ElementsAre;

// Support heights of one model on another: a kind the layout engine does not know.
struct Support {
  std::string below;            // model id
  std::string above;            // model id
  std::vector<double> heights;  // [m]
  friend bool operator==(const Support&, const Support&) = default;
};

// Its trait. The record reuses PairwiseRecord's shape (a real kind adds its message to
// store.proto).
struct SupportKind : PairKeyed {
  using Value = Support;
  using Record = ::hyperlayout::v1::PairwiseRecord;
  static constexpr absl::string_view kName = "test_support";
  static Key KeyOf(const Value& s) { return {s.below, s.above}; }
  static Record ToRecord(const Value& s) {
    Record r;
    r.set_dominant(s.below);
    r.set_secondary(s.above);
    r.mutable_poses()->Add(s.heights.begin(), s.heights.end());
    return r;
  }
  static absl::StatusOr<Value> FromRecord(const Record& r) {
    return Value{r.dominant(), r.secondary(), {r.poses().begin(), r.poses().end()}};
  }
  static absl::Status Validate(const Value& s) {
    HL_RETURN_IF_ERROR(internal::CheckId(s.below, "support below"));
    return internal::CheckId(s.above, "support above");
  }
};
static_assert(PriorKind<SupportKind>);

const Support kLampOnDesk{"desk", "lamp", {0.75, 0.76}};
const Support kBookOnDesk{"desk", "book", {0.75}};

std::string FreshDir() {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::path(::testing::TempDir()) /
                   ("hl_kind_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  return dir.string();
}

// Writes the two supports under version 1 and publishes it.
void PutSupports(PriorStore& store) {
  ASSERT_TRUE(store.Put<SupportKind>({kLampOnDesk, kBookOnDesk}, 1).ok());
  ASSERT_TRUE(store.PutMeta({1, "", ""}).ok());
}

void ExpectSupports(const PriorStore& store) {
  auto lamp = store.Get<SupportKind>({"desk", "lamp"});
  ASSERT_TRUE(lamp.ok()) << lamp.status();
  ASSERT_NE(*lamp, nullptr);
  EXPECT_EQ(**lamp, kLampOnDesk);
  auto absent = store.Get<SupportKind>({"desk", "sofa"});
  ASSERT_TRUE(absent.ok()) << absent.status();
  EXPECT_EQ(*absent, nullptr);
  std::vector<std::string> above;
  ASSERT_TRUE(store
                  .Visit<SupportKind>("desk",
                                      [&](const Support& s) {
                                        above.push_back(s.above);
                                        return absl::OkStatus();
                                      })
                  .ok());
  EXPECT_THAT(above, ElementsAre("book", "lamp"));
}

TEST(PriorKindTest, MemoryStoreKeepsAKindDefinedInATest) {
  auto store = NewMemoryStore();
  PutSupports(*store);
  ExpectSupports(*store);
}

TEST(PriorKindTest, RocksDbStoreKeepsAKindDefinedInATestAcrossReopen) {
  const std::string dir = FreshDir();
  {
    auto store = OpenRocksDbStore(dir);
    ASSERT_TRUE(store.ok()) << store.status();
    // A kind never written has no entries (and no column family yet).
    auto before = (*store)->Get<SupportKind>({"desk", "lamp"});
    ASSERT_TRUE(before.ok()) << before.status();
    EXPECT_EQ(*before, nullptr);
    PutSupports(**store);
    ExpectSupports(**store);
  }
  {
    // Its column family is on disk now: a read-write and a read-only open both find it.
    auto store = OpenRocksDbStore(dir);
    ASSERT_TRUE(store.ok()) << store.status();
    ExpectSupports(**store);
  }
  RocksDbStoreOptions read_only;
  read_only.read_only = true;
  auto store = OpenRocksDbStore(dir, read_only);
  ASSERT_TRUE(store.ok()) << store.status();
  ExpectSupports(**store);
  EXPECT_EQ((*store)->Put<SupportKind>({kLampOnDesk}).code(),
            absl::StatusCode::kFailedPrecondition);
  store->reset();
  std::filesystem::remove_all(dir);
}

TEST(PriorKindTest, BadEntriesOfATestKindAreRejectedByItsTrait) {
  auto store = NewMemoryStore();
  const absl::Status s = store->Put<SupportKind>({Support{"desk", "", {}}});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("support above"));
}

TEST(PriorKindTest, RemoteClientReadsAKindDefinedInATest) {
  auto store = NewMemoryStore();
  PutSupports(*store);
  StoreServiceImpl service(store.get());
  int port = 0;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  ASSERT_NE(server, nullptr);
  auto remote = RemotePriorSource::Connect(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  ASSERT_TRUE(remote.ok()) << remote.status();

  auto lamp = (*remote)->Get<SupportKind>({"desk", "lamp"});
  ASSERT_TRUE(lamp.ok()) << lamp.status();
  ASSERT_NE(*lamp, nullptr);
  EXPECT_EQ(**lamp, kLampOnDesk);
  auto absent = (*remote)->Get<SupportKind>({"desk", "sofa"});
  ASSERT_TRUE(absent.ok()) << absent.status();
  EXPECT_EQ(*absent, nullptr);
  remote->reset();
  server->Shutdown();
}

}  // namespace
}  // namespace hl::store
