// Faults a deployment meets, injected into real processes. A full disk under the coordinator's
// journal (a small tmpfs, so the test needs root to mount it): the coordinator refuses work with
// UNAVAILABLE instead of aborting (its health NOT_SERVING, on the health port too), and once the
// disk has room it takes the same job whole.
#include <sys/mount.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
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
  }

  std::string dir_, state_fs_;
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

}  // namespace
}  // namespace hl::cluster_test
