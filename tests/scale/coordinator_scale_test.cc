// A coordinator running job after job of 20,000 rooms (real processes on loopback: a coordinator
// and 2 workers): its memory does not grow with the jobs it finished, a client re-attaching to a
// finished job from sequence 1 gets every room once (from the journal), a restarted coordinator
// answers health at once and resumes an unfinished job with no room lost or duplicated, and
// retention shrinks the journal on disk once finished jobs expire.
#include <signal.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "process/child_process.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

namespace fs = std::filesystem;

constexpr int kRooms = 20000;

class CoordinatorScaleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestDir("coordinator_scale");
    MakeCorpusAndStore(300, dir_ + "/corpus", dir_ + "/store");
    Child corpus(
        {"corpus", "--rooms", absl::StrCat(kRooms), "--seed", "11", "--out", dir_ + "/rooms"},
        dir_ + "/make-rooms");
    ASSERT_EQ(corpus.Wait(absl::Seconds(300)), 0) << corpus.Stderr();
  }
  void TearDown() override {
    for (auto& w : workers_) w->Signal(SIGKILL);
    if (coordinator_) coordinator_->Signal(SIGKILL);
  }

  // Starts the coordinator (port 0: any) with `retain`; returns its port.
  int StartCoordinator(int port, const std::string& retain) {
    const std::string port_file = dir_ + "/coordinator.port";
    fs::remove(port_file);
    coordinator_ = std::make_unique<Child>(
        std::vector<std::string>{"coordinator", "--listen", absl::StrCat("127.0.0.1:", port),
                                 "--port-file", port_file, "--state", dir_ + "/state", "--store",
                                 dir_ + "/store", "--retain", retain},
        absl::StrCat(dir_, "/coordinator", ++runs_));
    return ReadPortFile(port_file);
  }

  std::unique_ptr<Child> Submit(int port, const std::vector<std::string>& extra,
                                const std::string& name) {
    std::vector<std::string> args = {
        "submit", "--coordinator",       absl::StrCat("127.0.0.1:", port),
        "--in",   dir_ + "/rooms/rooms", "--seed",
        "7",      "--no-previews",       "--print-events"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<Child>(args, dir_ + "/" + name);
  }

  std::string dir_;
  int runs_ = 0;
  std::unique_ptr<Child> coordinator_;
  std::vector<std::unique_ptr<Child>> workers_;
};

TEST_F(CoordinatorScaleTest, MemoryFollowsWhatIsInFlightAndRestartServesAtOnce) {
  int port = StartCoordinator(0, "0");
  ASSERT_GT(port, 0) << coordinator_->Stderr();
  for (int i = 0; i < 2; ++i) {
    workers_.push_back(std::make_unique<Child>(
        std::vector<std::string>{"worker", "--coordinator", absl::StrCat("127.0.0.1:", port),
                                 "--slots", "1", "--id", absl::StrCat("w", i)},
        absl::StrCat(dir_, "/worker", i)));
  }

  // Two jobs, one after the other; the coordinator's resident set after each.
  std::map<std::string, int64_t> rss, journal;
  for (const std::string job : {"first", "second"}) {
    auto submit = Submit(port, {"--job-id", job, "--out", dir_ + "/out-" + job}, "submit-" + job);
    ASSERT_EQ(submit->Wait(absl::Seconds(600)), 0) << submit->Stderr();
    EXPECT_EQ(ParseReceived(submit->Stdout()).size(), static_cast<size_t>(kRooms));
    rss[job] = process::ResidentBytes(coordinator_->pid());
    journal[job] = process::DirectoryBytes(dir_ + "/state");
  }
  std::printf("coordinator resident set after the first job: %.1f MB, after the second: %.1f MB\n",
              static_cast<double>(rss["first"]) / 1e6, static_cast<double>(rss["second"]) / 1e6);
  // A coordinator that kept its jobs' rooms and events would hold ~5 KB more per room (100 MB
  // per job here); what it keeps of a finished job is its status.
  EXPECT_LT(rss["second"], rss["first"] + rss["first"] / 10);
  EXPECT_LT(rss["second"], int64_t{256} << 20);
  EXPECT_GT(journal["second"], journal["first"]);  // --retain 0 keeps both

  // Re-attaching to the finished first job from sequence 1: every room once, from the journal.
  {
    auto again =
        Submit(port, {"--job", "first", "--from", "1", "--out", dir_ + "/again"}, "reattach-first");
    ASSERT_EQ(again->Wait(absl::Seconds(300)), 0) << again->Stderr();
    auto received = ParseReceived(again->Stdout());
    EXPECT_EQ(received.size(), static_cast<size_t>(kRooms));
    for (const auto& [key, r] : received) ASSERT_EQ(received.count(key), 1u) << key.first;
  }

  // A third job, cut by a killed coordinator.
  auto third =
      Submit(port, {"--job-id", "third", "--out", dir_ + "/out-third", "--reconnect-s", "0"},
             "submit-third1");
  ASSERT_TRUE(WaitForResults(third->stdout_path(), 2000, absl::Seconds(300))) << third->Stderr();
  coordinator_->Signal(SIGKILL);
  coordinator_->Wait();
  EXPECT_NE(third->Wait(absl::Seconds(60)), 0);
  const auto before = ParseReceived(third->Stdout());
  ASSERT_LT(before.size(), static_cast<size_t>(kRooms)) << "the job finished before the kill";

  // Restart: health answers at once, then the third job resumes.
  const absl::Time start = absl::Now();
  ASSERT_EQ(StartCoordinator(port, "0"), port) << coordinator_->Stderr();
  std::string health;
  while (health.empty() && absl::Now() - start < absl::Seconds(2)) health = HealthCheck(port);
  EXPECT_FALSE(health.empty()) << "no health answer within 2 s of the restart";
  auto resumed = Submit(port, {"--job", "third", "--out", dir_ + "/out-third"}, "submit-third2");
  ASSERT_EQ(resumed->Wait(absl::Seconds(600)), 0) << resumed->Stderr();
  auto all = before;
  for (const auto& entry : ParseReceived(resumed->Stdout())) all.insert(entry);
  std::map<std::pair<std::string, int>, int> counts;
  for (const auto& [key, r] : all) ++counts[key];
  EXPECT_EQ(counts.size(), static_cast<size_t>(kRooms));
  for (const auto& [key, n] : counts) ASSERT_EQ(n, 1) << key.first;

  // A restart with a retention of 1 s: the finished jobs expire and leave the journal, and its
  // files shrink.
  const int64_t journal_before = process::DirectoryBytes(dir_ + "/state");
  coordinator_->Signal(SIGTERM);
  ASSERT_EQ(coordinator_->Wait(), 0) << coordinator_->Stderr();
  ASSERT_EQ(StartCoordinator(port, "1s"), port) << coordinator_->Stderr();
  const absl::Time deadline = absl::Now() + absl::Seconds(60);
  int64_t journal_after = process::DirectoryBytes(dir_ + "/state");
  while (journal_after * 2 >= journal_before && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(200));
    journal_after = process::DirectoryBytes(dir_ + "/state");
  }
  std::printf("journal: %.1f MB with three finished jobs, %.1f MB after they expired\n",
              static_cast<double>(journal_before) / 1e6, static_cast<double>(journal_after) / 1e6);
  EXPECT_LT(journal_after * 2, journal_before);
  Child get({"jobs", "get", "first", "--coordinator", absl::StrCat("127.0.0.1:", port)},
            dir_ + "/get-first");
  EXPECT_NE(get.Wait(), 0) << get.Stdout();  // deleted by the retention
}

}  // namespace
}  // namespace hl::cluster_test
