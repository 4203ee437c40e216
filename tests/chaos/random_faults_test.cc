// Random faults in real processes: a standalone prior store, a coordinator and two workers, each
// SIGKILLed (and restarted) or SIGSTOPped (and continued) at random moments, while one client
// submits job after job of default-corpus rooms. Every job must end with exactly one result for
// each (room, layout) - none lost, none duplicated - the laid-out ones with the bytes of
// `hyperlayout layout`, and no process may die of anything but the test's own signals.
//
// The short form runs in the suite (HL_CHAOS_SECONDS, default 40); scripts/chaos.sh MINUTES runs
// the long one and prints the same figures.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "tests/cluster/cluster_helpers.h"

namespace hl::cluster_test {
namespace {

constexpr int kWorkers = 2;
constexpr int kLayoutsPerRoom = 2;

int ChaosSeconds() {
  int seconds = 40;
  if (const char* env = std::getenv("HL_CHAOS_SECONDS")) {
    if (!absl::SimpleAtoi(env, &seconds) || seconds <= 0) seconds = 40;
  }
  return seconds;
}

// One process of the cluster, restartable on the same port.
struct Process {
  Process() = default;
  Process(std::string name_in, std::vector<std::string> args_in, std::string port_file_in)
      : name(std::move(name_in)), args(std::move(args_in)), port_file(std::move(port_file_in)) {}

  std::string name;
  std::vector<std::string> args;  // port 0 in args the first time, then the bound port
  std::string port_file;
  int port = 0;
  int runs = 0;
  std::unique_ptr<Child> child;
};

// The last `n` lines of `text`.
std::string LastLines(const std::string& text, int n) {
  size_t start = text.size();
  for (int i = 0; i <= n && start != std::string::npos && start > 0; ++i) {
    start = text.rfind('\n', start - 1);
  }
  return start == std::string::npos || start == 0 ? text : text.substr(start + 1);
}

class RandomFaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = TestDir("random_faults");
    MakeCorpusAndStore(300, dir_ + "/corpus", dir_ + "/store");
    in_ = dir_ + "/in";
    CopyRooms(dir_ + "/corpus", 120, in_);
  }

  void TearDown() override {
    for (Process* p : All()) {
      if (p->child) p->child->Signal(SIGKILL);
    }
  }

  std::vector<Process*> All() {
    std::vector<Process*> all = {&store_, &coordinator_};
    for (Process& w : workers_) all.push_back(&w);
    return all;
  }

  // Starts `p` (again); its port stays the one it bound first. False when it did not come up.
  bool Start(Process& p) {
    std::vector<std::string> args = p.args;
    if (!p.port_file.empty()) {
      std::remove(p.port_file.c_str());
      for (std::string& a : args) {
        if (a == "127.0.0.1:0" && p.port > 0) a = absl::StrCat("127.0.0.1:", p.port);
      }
    }
    p.child = std::make_unique<Child>(args, absl::StrCat(dir_, "/", p.name, "-", ++p.runs));
    if (p.port_file.empty()) return true;
    const int bound = ReadPortFile(p.port_file);
    if (bound <= 0) return false;
    p.port = bound;
    return true;
  }

  std::string dir_, in_;
  Process store_, coordinator_;
  std::vector<Process> workers_ = std::vector<Process>(kWorkers);
};

TEST_F(RandomFaultsTest, EveryRoomEndsWithExactlyOneResultAndTheLayoutsOfASingleProcess) {
  const int seconds = ChaosSeconds();
  store_ = Process("store",
                   {"store", "--listen", "127.0.0.1:0", "--store", dir_ + "/store", "--port-file",
                    dir_ + "/store.port"},
                   dir_ + "/store.port");
  ASSERT_TRUE(Start(store_)) << store_.child->Stderr();
  coordinator_ = Process(
      "coordinator",
      {"coordinator", "--listen", "127.0.0.1:0", "--state", dir_ + "/state", "--store-addr",
       absl::StrCat("127.0.0.1:", store_.port), "--port-file", dir_ + "/coordinator.port",
       "--heartbeat-timeout-ms", "1500", "--heartbeat-interval-ms", "100", "--shard-size", "4"},
      dir_ + "/coordinator.port");
  ASSERT_TRUE(Start(coordinator_)) << coordinator_.child->Stderr();
  const std::string target = absl::StrCat("127.0.0.1:", coordinator_.port);
  for (int i = 0; i < kWorkers; ++i) {
    workers_[i] = Process(
        absl::StrCat("worker", i),
        {"worker", "--coordinator", target, "--slots", "1", "--id", absl::StrCat("w", i)}, "");
    ASSERT_TRUE(Start(workers_[i]));
  }

  // Faults, from another thread until `stop`: a random process is killed or stopped.
  std::map<std::string, int> faults;  // kind -> count
  std::vector<std::string> crashes;   // processes that died of something else
  absl::Notification stop;
  std::thread injector([&] {
    std::mt19937 random(20261217);
    std::uniform_real_distribution<double> pause(0.5, 2.5);
    std::uniform_real_distribution<double> held(0.3, 2.5);
    std::vector<std::pair<size_t, bool>> plan;  // (process, SIGKILL or else SIGSTOP)
    int rounds = 0;
    while (!stop.WaitForNotificationWithTimeout(absl::Seconds(pause(random)))) {
      std::vector<Process*> all = All();
      for (Process* p : all) {
        if (!p->child->running()) {
          crashes.push_back(absl::StrCat(
              p->name, " exited by itself (exit code ", p->child->Wait(absl::ZeroDuration()),
              "; 128 + signal "
              "when killed), log ",
              p->child->stdout_path(), ", its end:\n",
              LastLines(ReadFile(p->child->stdout_path()), 8), "stderr: ", p->child->Stderr()));
          Start(*p);
        }
      }
      // Every (process, fault) pair once in a shuffled round, then at random.
      if (plan.empty() && rounds++ == 0) {
        for (size_t i = 0; i < all.size(); ++i) {
          plan.push_back({i, true});
          plan.push_back({i, false});
        }
        std::shuffle(plan.begin(), plan.end(), random);
      }
      std::pair<size_t, bool> next = {
          std::uniform_int_distribution<size_t>(0, all.size() - 1)(random),
          std::bernoulli_distribution(0.5)(random)};
      if (!plan.empty()) {
        next = plan.back();
        plan.pop_back();
      }
      Process& p = *all[next.first];
      const bool kill9 = next.second;
      const absl::Duration down = absl::Seconds(held(random));
      if (kill9) {
        ++faults[absl::StrCat("SIGKILL ", p.name)];
        p.child->Signal(SIGKILL);
        p.child->Wait();
        absl::SleepFor(down);
        if (!Start(p)) crashes.push_back(absl::StrCat(p.name, " did not restart"));
      } else {
        ++faults[absl::StrCat("SIGSTOP ", p.name)];
        p.child->Signal(SIGSTOP);
        absl::SleepFor(down);
        p.child->Signal(SIGCONT);
      }
    }
  });

  // Jobs, one after another, until the time is up.
  const absl::Time end = absl::Now() + absl::Seconds(seconds);
  int jobs = 0, units = 0, lost = 0, duplicated = 0, failed = 0, not_started = 0;
  std::vector<std::string> outs;
  while (absl::Now() < end || jobs == 0) {
    const std::string out = absl::StrCat(dir_, "/job", ++jobs);
    Child submit({"submit", "--coordinator", target, "--in", in_, "--out", out, "--seed", "7",
                  "--layouts-per-room", absl::StrCat(kLayoutsPerRoom), "--print-events",
                  "--no-previews", "--reconnect-s", "120"},
                 out);
    const int code = submit.Wait(absl::Seconds(600));
    if (code == 1 && submit.Stdout().find("job ") == std::string::npos) {
      // Started while the coordinator was down: a client that never reached it fails at once
      // (a wrong address is reported, not waited for) and submitted nothing. Start it again.
      ++not_started;
      --jobs;
      absl::SleepFor(absl::Milliseconds(300));
      continue;
    }
    // 0: all laid out; 2: some rooms failed (each with a result naming it).
    EXPECT_TRUE(code == 0 || code == 2) << "job " << jobs << " exit " << code << "\n"
                                        << submit.Stderr();
    std::map<std::pair<std::string, int>, int> counts;
    for (const auto& [key, result] : ParseReceived(submit.Stdout())) {
      ++counts[key];
      if (!result.ok) ++failed;
    }
    const int expected = 120 * kLayoutsPerRoom;
    units += expected;
    lost += expected - static_cast<int>(counts.size());
    for (const auto& [key, n] : counts) duplicated += n - 1;
    outs.push_back(out);
  }
  stop.Notify();
  injector.join();
  for (Process* p : All()) p->child->Signal(SIGCONT);

  int total_faults = 0;
  std::vector<std::string> kinds;
  for (const auto& [kind, n] : faults) {
    total_faults += n;
    kinds.push_back(absl::StrCat(kind, " ", n));
  }
  const std::string figures = absl::StrFormat(
      "chaos: %d s, %d faults (%s), %d jobs, %d room layouts submitted, %d lost, %d duplicated, "
      "%d failed with a named error (%d clients started while the coordinator was down, again)",
      seconds, total_faults, absl::StrJoin(kinds, ", "), jobs, units, lost, duplicated, failed,
      not_started);
  std::printf("%s\n", figures.c_str());
  RecordProperty("figures", figures);
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(duplicated, 0);
  EXPECT_TRUE(crashes.empty()) << absl::StrJoin(crashes, "\n");

  // The processes stop cleanly, and a single process on the same store lays out the same bytes.
  for (Process* p : All()) {
    p->child->Signal(SIGTERM);
    EXPECT_EQ(p->child->Wait(absl::Seconds(20)), 0) << p->name << ": " << p->child->Stderr();
  }
  Child layout(
      {"layout", "--store", dir_ + "/store", "--in", in_, "--out", dir_ + "/single", "--seed", "7",
       "--layouts-per-room", absl::StrCat(kLayoutsPerRoom), "--no-previews"},
      dir_ + "/layout");
  ASSERT_EQ(layout.Wait(absl::Seconds(120)), 0) << layout.Stderr();
  const std::map<std::string, std::string> single = LayoutsWithoutTiming(dir_ + "/single");
  ASSERT_EQ(single.size(), static_cast<size_t>(120 * kLayoutsPerRoom));
  for (const std::string& out : outs) {
    for (const auto& [name, text] : LayoutsWithoutTiming(out)) {
      auto it = single.find(name);
      ASSERT_NE(it, single.end()) << out << ": " << name;
      EXPECT_EQ(it->second, text) << out << ": " << name;
    }
  }
}

}  // namespace
}  // namespace hl::cluster_test
