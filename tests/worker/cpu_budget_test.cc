// The worker's CPU budget: cgroup quota parsing, and the files of a cgroup tree laid out in a
// scratch folder as /proc and /sys are.
#include "worker/cpu_budget.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "gtest/gtest.h"

namespace hl::worker {
namespace {

namespace fs = std::filesystem;

TEST(CpuBudgetTest, CpuMaxIsTheQuotaOverThePeriodRoundedUp) {
  EXPECT_EQ(CpusOfCpuMax("200000 100000"), 2);
  EXPECT_EQ(CpusOfCpuMax("150000 100000\n"), 2);
  EXPECT_EQ(CpusOfCpuMax("100000 100000"), 1);
  EXPECT_EQ(CpusOfCpuMax("50000 100000"), 1);  // half a CPU still runs one task
  EXPECT_EQ(CpusOfCpuMax("1 100000"), 1);
  EXPECT_EQ(CpusOfCpuMax("3200000 100000"), 32);
}

TEST(CpuBudgetTest, NoLimitAndGarbageAreNoLimit) {
  EXPECT_EQ(CpusOfCpuMax("max 100000"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("max"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax(""), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("garbage"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("200000 100000 7"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("200000 0"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("-5 100000"), std::nullopt);
  EXPECT_EQ(CpusOfCpuMax("2e5 100000"), std::nullopt);
}

TEST(CpuBudgetTest, CfsQuotaOfCgroupV1) {
  EXPECT_EQ(CpusOfCfsQuota("250000\n", "100000\n"), 3);
  EXPECT_EQ(CpusOfCfsQuota("-1", "100000"), std::nullopt);
  EXPECT_EQ(CpusOfCfsQuota("x", "100000"), std::nullopt);
  EXPECT_EQ(CpusOfCfsQuota("100000", ""), std::nullopt);
}

class CgroupTreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) /
            ("hl_cgroup_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "proc/self");
  }
  void TearDown() override { fs::remove_all(root_); }

  void Write(const std::string& relative, const std::string& text) {
    const fs::path path = root_ / relative;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::trunc) << text;
  }

  fs::path root_;
};

TEST_F(CgroupTreeTest, ContainerWithACgroupNamespaceReadsTheMountsCpuMax) {
  Write("proc/self/cgroup", "0::/\n");
  Write("sys/fs/cgroup/cpu.max", "150000 100000\n");
  const std::optional<CgroupCpuLimit> limit = ReadCgroupCpuLimit(root_.string());
  ASSERT_TRUE(limit.has_value());
  EXPECT_EQ(limit->cpus, 2);
  EXPECT_EQ(limit->text, "150000 100000");
  EXPECT_EQ(limit->file, (root_ / "sys/fs/cgroup/cpu.max").string());
}

TEST_F(CgroupTreeTest, TheTightestQuotaOfTheCgroupAndItsAncestorsBinds) {
  Write("proc/self/cgroup", "0::/kubepods/pod-a/worker\n");
  Write("sys/fs/cgroup/kubepods/cpu.max", "max 100000\n");
  Write("sys/fs/cgroup/kubepods/pod-a/cpu.max", "300000 100000\n");
  Write("sys/fs/cgroup/kubepods/pod-a/worker/cpu.max", "800000 100000\n");
  const std::optional<CgroupCpuLimit> limit = ReadCgroupCpuLimit(root_.string());
  ASSERT_TRUE(limit.has_value());
  EXPECT_EQ(limit->cpus, 3);
  EXPECT_EQ(limit->file, (root_ / "sys/fs/cgroup/kubepods/pod-a/cpu.max").string());
}

TEST_F(CgroupTreeTest, CgroupV1QuotaAndPeriod) {
  Write("proc/self/cgroup", "4:memory:/docker/abc\n3:cpu,cpuacct:/docker/abc\n0::/\n");
  Write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_quota_us", "400000\n");
  Write("sys/fs/cgroup/cpu,cpuacct/docker/abc/cpu.cfs_period_us", "100000\n");
  Write("sys/fs/cgroup/cpu,cpuacct/cpu.cfs_quota_us", "-1\n");
  Write("sys/fs/cgroup/cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  const std::optional<CgroupCpuLimit> limit = ReadCgroupCpuLimit(root_.string());
  ASSERT_TRUE(limit.has_value());
  EXPECT_EQ(limit->cpus, 4);
  EXPECT_EQ(limit->text, "400000/100000");
}

TEST_F(CgroupTreeTest, NoQuotaNoFilesOrGarbageIsNoLimit) {
  EXPECT_EQ(ReadCgroupCpuLimit(root_.string()), std::nullopt);  // no /proc/self/cgroup
  Write("proc/self/cgroup", "0::/\n");
  EXPECT_EQ(ReadCgroupCpuLimit(root_.string()), std::nullopt);  // no cpu.max
  Write("sys/fs/cgroup/cpu.max", "max 100000\n");
  EXPECT_EQ(ReadCgroupCpuLimit(root_.string()), std::nullopt);
  Write("sys/fs/cgroup/cpu.max", "lots\n");
  EXPECT_EQ(ReadCgroupCpuLimit(root_.string()), std::nullopt);
}

TEST(CpuBudgetTest, ThisProcessGetsAtLeastOneCpuAndNoMoreThanItsAffinity) {
  const CpuBudget budget = DetectCpuBudget();
  EXPECT_GE(budget.cpus, 1);
  EXPECT_LE(budget.cpus, AffinityCpus());
  EXPECT_LE(AffinityCpus(), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  EXPECT_FALSE(budget.reason.empty());
}

}  // namespace
}  // namespace hl::worker
