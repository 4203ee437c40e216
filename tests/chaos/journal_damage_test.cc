// A coordinator journal damaged on disk (a table block overwritten while the coordinator was
// stopped): the coordinator still starts (recovery reads no finished job's entries), `journal
// verify` names the damaged job and the whole one, `journal salvage` keeps what can be read, and
// the restarted coordinator fails the damaged job with DATA_LOSS while the whole one is served
// again, every room once, with its first bytes.
#include <signal.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "coordinator/journal_families.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rocksdb/db.h"
#include "rocksdb/options.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class JournalDamageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestDir("journal_damage");
    MakeCorpusAndStore(300, dir_ + "/corpus", dir_ + "/store");
    CopyRooms(dir_ + "/corpus", 60, dir_ + "/big");
    CopyRooms(dir_ + "/corpus", 20, dir_ + "/small");
    state_ = dir_ + "/state";
  }
  void TearDown() override {
    for (auto* c : {worker_.get(), coordinator_.get()}) {
      if (c) c->Signal(SIGKILL);
    }
  }

  // Starts the coordinator (on `port`, 0: any) and returns its port; 0 when it did not start.
  int StartCoordinator(int port) {
    const std::string port_file = dir_ + "/coordinator.port";
    fs::remove(port_file);
    coordinator_ = std::make_unique<Child>(
        std::vector<std::string>{"coordinator", "--listen", absl::StrCat("127.0.0.1:", port),
                                 "--port-file", port_file, "--state", state_, "--store",
                                 dir_ + "/store"},
        absl::StrCat(dir_, "/coordinator", ++runs_));
    return ReadPortFile(port_file, absl::Seconds(10));
  }

  std::unique_ptr<Child> Submit(int port, const std::vector<std::string>& extra,
                                const std::string& out) {
    std::vector<std::string> args = {"submit",
                                     "--coordinator",
                                     absl::StrCat("127.0.0.1:", port),
                                     "--out",
                                     out,
                                     "--seed",
                                     "7",
                                     "--layouts-per-room",
                                     "2",
                                     "--print-events",
                                     "--no-previews"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<Child>(args, out);
  }

  std::string dir_, state_;
  int runs_ = 0;
  std::unique_ptr<Child> coordinator_, worker_;
};

TEST_F(JournalDamageTest, DamagedJobFailsWithDataLossAndTheWholeOneIsServedAfterASalvage) {
  int port = StartCoordinator(0);
  ASSERT_GT(port, 0) << coordinator_->Stderr();
  worker_ = std::make_unique<Child>(
      std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port)},
      dir_ + "/worker");
  auto big = Submit(port, {"--in", dir_ + "/big", "--job-id", "big"}, dir_ + "/out-big");
  ASSERT_EQ(big->Wait(absl::Seconds(120)), 0) << big->Stderr();
  auto small = Submit(port, {"--in", dir_ + "/small", "--job-id", "small"}, dir_ + "/out-small");
  ASSERT_EQ(small->Wait(absl::Seconds(120)), 0) << small->Stderr();
  coordinator_->Signal(SIGTERM);
  ASSERT_EQ(coordinator_->Wait(), 0) << coordinator_->Stderr();

  // The journal's entries go into a table (as they do once its memtable fills), and a block of
  // the largest is overwritten: rooms and events each have their tables, ordered by job, and
  // "big" holds most of each.
  {
    absl::StatusOr<coordinator::JournalDb> db =
        coordinator::JournalDb::Open(state_, rocksdb::Options(), /*read_only=*/false);
    ASSERT_TRUE(db.ok()) << db.status();
    ASSERT_TRUE(db->FlushAll().ok());
  }
  ASSERT_NE(DamageLargestFile(state_, ".sst", 0.3), "");

  // Recovery reads no finished job's rooms or events, so the coordinator starts on the damaged
  // journal and serves (damage in a finished job is met when its events are read, as DATA_LOSS).
  ASSERT_EQ(StartCoordinator(port), port) << coordinator_->Stderr();
  {
    Child get({"jobs", "get", "small", "--coordinator", absl::StrCat("127.0.0.1:", port)},
              dir_ + "/get-small");
    EXPECT_EQ(get.Wait(), 0) << get.Stderr();
    EXPECT_THAT(get.Stdout(), HasSubstr("done"));
  }
  coordinator_->Signal(SIGTERM);
  ASSERT_EQ(coordinator_->Wait(), 0) << coordinator_->Stderr();

  Child verify({"journal", "verify", "--state", state_}, dir_ + "/verify");
  EXPECT_EQ(verify.Wait(), 1) << verify.Stderr();
  EXPECT_THAT(verify.Stdout(), HasSubstr("job big: "));
  EXPECT_THAT(verify.Stdout(), HasSubstr("DAMAGED"));
  EXPECT_THAT(verify.Stdout(), HasSubstr("job small: JOB_DONE sealed, 20 rooms, 41 events: whole"));

  Child salvage({"journal", "salvage", "--state", state_}, dir_ + "/salvage");
  ASSERT_EQ(salvage.Wait(), 0) << salvage.Stderr();
  EXPECT_THAT(salvage.Stdout(), HasSubstr("salvaged: "));

  ASSERT_EQ(StartCoordinator(port), port) << coordinator_->Stderr();
  Child get({"jobs", "get", "big", "--coordinator", absl::StrCat("127.0.0.1:", port)},
            dir_ + "/get-big");
  EXPECT_EQ(get.Wait(), 0) << get.Stderr();
  EXPECT_THAT(get.Stdout(), HasSubstr("failed"));
  EXPECT_THAT(get.Stdout(), HasSubstr("DATA_LOSS"));

  // The whole job is served again from the journal: every unit once, the same bytes.
  auto again = Submit(port, {"--in", dir_ + "/small", "--job", "small", "--reconnect-s", "0"},
                      dir_ + "/out-small-again");
  ASSERT_EQ(again->Wait(absl::Seconds(60)), 0) << again->Stderr();
  const auto received = ParseReceived(again->Stdout());
  EXPECT_EQ(received.size(), 40u);
  for (const auto& [key, result] : received) EXPECT_EQ(received.count(key), 1u) << key.first;
  EXPECT_EQ(LayoutsWithoutTiming(dir_ + "/out-small-again"),
            LayoutsWithoutTiming(dir_ + "/out-small"));
  EXPECT_TRUE(coordinator_->running());
}

}  // namespace
}  // namespace hl::cluster_test
