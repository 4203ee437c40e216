// Faults a deployment meets, injected into real processes. A full disk under the coordinator's
// journal (a small tmpfs, so the test needs root to mount it): the coordinator refuses work with
// UNAVAILABLE instead of aborting (its health NOT_SERVING, on the health port too), and once the
// disk has room it takes the same job whole. A full disk under the prior store: a coordinator
// cannot start on it and says why (RocksDB's own log aborted the process there), and one that runs
// while it fills keeps the rooms that wait for new hyper-relations until there is room, then
// finishes them, each once.
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "store/rocksdb_store.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class DiskFullTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
    dir_ = TestDir("disk_full");
    state_fs_ = dir_ + "/state-fs";
    fs::create_directories(state_fs_);
    // 18 MB: the journal's log preallocates 4 MB, which leaves less than its 16 MB reserve.
    ASSERT_EQ(mount("tmpfs", state_fs_.c_str(), "tmpfs", 0, "size=18m"), 0) << "mount failed";
    mounted_ = true;
  }
  void TearDown() override {
    for (auto* c : {worker_.get(), coordinator_.get()}) {
      if (c) c->Signal(SIGTERM);
    }
    for (auto* c : {worker_.get(), coordinator_.get()}) {
      if (c) c->Wait(absl::Seconds(10));
    }
    if (mounted_) umount2(state_fs_.c_str(), MNT_DETACH);
    if (!store_fs_.empty()) umount2(store_fs_.c_str(), MNT_DETACH);
  }

  // A tmpfs of `size` ("48m") for the prior store, at store_fs_.
  void MountStoreFs(const std::string& size) {
    store_fs_ = dir_ + "/store-fs";
    fs::create_directories(store_fs_);
    ASSERT_EQ(mount("tmpfs", store_fs_.c_str(), "tmpfs", 0, ("size=" + size).c_str()), 0);
  }

  // Fills the store's file system up to `leave` bytes free with one file, `fill`.
  void FillStoreFs(uint64_t leave) {
    struct statvfs vfs {};
    ASSERT_EQ(statvfs(store_fs_.c_str(), &vfs), 0);
    const uint64_t free_bytes = uint64_t{vfs.f_bavail} * vfs.f_frsize;
    ASSERT_GT(free_bytes, leave);
    std::ofstream fill(store_fs_ + "/fill", std::ios::binary);
    const std::string block(1 << 16, 'f');
    for (uint64_t left = free_bytes - leave; left > 0;) {
      const uint64_t n = std::min<uint64_t>(left, block.size());
      fill.write(block.data(), static_cast<std::streamsize>(n));
      left -= n;
    }
    ASSERT_TRUE(fill.good());
  }

  std::string dir_, state_fs_, store_fs_;
  bool mounted_ = false;
  std::unique_ptr<Child> coordinator_, worker_;
};

TEST_F(DiskFullTest, FullJournalDiskRefusesWorkAndTheJobRunsWholeOnceThereIsRoom) {
  MakeCorpusAndStore(300, dir_ + "/corpus", dir_ + "/store");
  const std::string port_file = dir_ + "/port";
  const std::string health_port_file = dir_ + "/health-port";
  coordinator_ = std::make_unique<Child>(
      std::vector<std::string>{"coordinator", "--listen", "127.0.0.1:0", "--port-file", port_file,
                               "--state", state_fs_ + "/state", "--store", dir_ + "/store",
                               "--health-listen", "127.0.0.1:0", "--health-port-file",
                               health_port_file},
      dir_ + "/coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator_->Stderr();
  const int health_port = ReadPortFile(health_port_file);
  ASSERT_GT(health_port, 0) << coordinator_->Stderr();
  EXPECT_EQ(HealthCheck(health_port), "SERVING");
  worker_ = std::make_unique<Child>(
      std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                               "--slots", "1"},
      dir_ + "/worker");
  auto submit = [&](const std::string& out) {
    return std::make_unique<Child>(
        std::vector<std::string>{"submit", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                 "--in", dir_ + "/corpus/rooms", "--out", out, "--print-events",
                                 "--no-previews", "--reconnect-s", "0"},
        out);
  };
  auto refused = submit(dir_ + "/full");
  EXPECT_EQ(refused->Wait(absl::Seconds(60)), 1);
  EXPECT_THAT(refused->Stderr(), HasSubstr("cannot write its journal"));
  EXPECT_TRUE(ParseReceived(refused->Stdout()).empty());  // nothing published unpersisted
  EXPECT_TRUE(coordinator_->running()) << coordinator_->Stderr();
  // The plaintext health port tells probes what the main port's health service does.
  EXPECT_EQ(AwaitHealth(health_port, "NOT_SERVING"), "NOT_SERVING");
  EXPECT_EQ(HealthCheck(health_port, "liveness"), "SERVING");

  ASSERT_EQ(mount("tmpfs", state_fs_.c_str(), "tmpfs", MS_REMOUNT, "size=96m"), 0);
  std::unique_ptr<Child> accepted;
  for (int attempt = 0; attempt < 20; ++attempt) {
    accepted = submit(absl::StrCat(dir_, "/room-", attempt));
    if (accepted->Wait(absl::Seconds(120)) == 0) break;
    sleep(1);  // the coordinator retries its journal every tick
  }
  ASSERT_EQ(accepted->Wait(absl::Seconds(1)), 0) << accepted->Stderr();
  const auto received = ParseReceived(accepted->Stdout());
  EXPECT_EQ(received.size(), 300u);
  for (const auto& [room, result] : received) {
    EXPECT_EQ(received.count(room), 1u) << room.first;
    EXPECT_TRUE(result.ok) << room.first;
  }
  EXPECT_TRUE(coordinator_->running());
  EXPECT_EQ(AwaitHealth(health_port, "SERVING"), "SERVING");
}

TEST_F(DiskFullTest, CoordinatorOnAFullStoreDiskExitsSayingSo) {
  ASSERT_NO_FATAL_FAILURE(MountStoreFs("40m"));
  MakeCorpusAndStore(50, dir_ + "/corpus", store_fs_ + "/store");
  // The store's log holds what the publication wrote since its last flush: opening replays it into
  // a table, which needs room.
  {
    absl::StatusOr<std::unique_ptr<store::PriorStore>> store =
        store::OpenRocksDbStore(store_fs_ + "/store");
    ASSERT_TRUE(store.ok()) << store.status();
    priors::HyperRelation relation;
    relation.key = priors::HyperKey::Make("m0", {"m1", "m2"});
    relation.priors = {{0, 0}};
    ASSERT_TRUE((*store)->PutHyper(relation).ok());
  }
  ASSERT_NO_FATAL_FAILURE(FillStoreFs(0));
  coordinator_ = std::make_unique<Child>(
      std::vector<std::string>{"coordinator", "--listen", "127.0.0.1:0", "--state", dir_ + "/state",
                               "--store", store_fs_ + "/store"},
      dir_ + "/coordinator");
  EXPECT_EQ(coordinator_->Wait(absl::Seconds(30)), 1) << coordinator_->Stderr();
  EXPECT_THAT(coordinator_->Stderr(), HasSubstr("No space left on device"));
  EXPECT_THAT(coordinator_->Stderr(), HasSubstr(store_fs_ + "/store"));
}

TEST_F(DiskFullTest, FullStoreDiskHoldsRoomsWaitingForHyperRelationsUntilThereIsRoom) {
  ASSERT_NO_FATAL_FAILURE(MountStoreFs("64m"));
  MakeCorpusAndStore(300, dir_ + "/corpus", store_fs_ + "/store");
  const std::string port_file = dir_ + "/port";
  coordinator_ = std::make_unique<Child>(
      std::vector<std::string>{"coordinator", "--listen", "127.0.0.1:0", "--port-file", port_file,
                               "--state", dir_ + "/state", "--store", store_fs_ + "/store"},
      dir_ + "/coordinator");
  const int port = ReadPortFile(port_file);
  ASSERT_GT(port, 0) << coordinator_->Stderr();
  // Less than the store's reserve is left: the hyper-relations the rooms wait for cannot be
  // written (the corpus's rooms need some: a fresh store has none).
  ASSERT_NO_FATAL_FAILURE(FillStoreFs(uint64_t{4} << 20));
  worker_ = std::make_unique<Child>(
      std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                               "--slots", "1"},
      dir_ + "/worker");
  Child submit(std::vector<std::string>{"submit", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                        "--in", dir_ + "/corpus/rooms", "--out", dir_ + "/out",
                                        "--print-events", "--no-previews"},
               dir_ + "/submit");
  // The coordinator's log (its stdout) says why they wait.
  for (int i = 0; i < 100 && !absl::StrContains(coordinator_->Stdout(), "disk full?"); ++i) {
    usleep(100'000);
  }
  EXPECT_THAT(coordinator_->Stdout(), HasSubstr("hyper-relation cannot be written"));
  EXPECT_THAT(coordinator_->Stdout(), HasSubstr("disk full?"));
  sleep(2);
  EXPECT_TRUE(submit.running()) << submit.Stderr();  // rooms wait: none failed for the disk
  EXPECT_TRUE(coordinator_->running()) << coordinator_->Stderr();

  fs::remove(store_fs_ + "/fill");
  ASSERT_EQ(submit.Wait(absl::Seconds(120)), 0) << submit.Stderr();
  const auto received = ParseReceived(submit.Stdout());
  EXPECT_EQ(received.size(), 300u);
  for (const auto& [room, result] : received) {
    EXPECT_EQ(received.count(room), 1u) << room.first;
    EXPECT_TRUE(result.ok) << room.first;
  }
  EXPECT_TRUE(coordinator_->running()) << coordinator_->Stderr();
}

}  // namespace
}  // namespace hl::cluster_test
