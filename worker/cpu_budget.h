// How many CPUs this process may keep busy: the CPUs of its affinity mask, bounded by the CPU
// quota of its cgroup (v2 `cpu.max`, v1 `cpu.cfs_quota_us` over `cpu.cfs_period_us`). A
// container's CPU limit shows only as that quota; std::thread::hardware_concurrency counts the
// machine's CPUs, and a worker with one slot per machine CPU in a 2-CPU pod is throttled.
// Stateless functions; thread-safe.
#pragma once

#include <optional>
#include <string>

#include "absl/strings/string_view.h"

namespace hl::worker {

// The CPUs a cgroup v2 `cpu.max` allows: "150000 100000" (quota and period [us]) -> 2, the quota
// over the period rounded up and at least 1. nullopt for "max ..." (no limit) and for text that
// does not parse.
[[nodiscard]] std::optional<int> CpusOfCpuMax(absl::string_view text);
// The same for cgroup v1's two files: `quota_us` "-1" is no limit.
[[nodiscard]] std::optional<int> CpusOfCfsQuota(absl::string_view quota_us,
                                                absl::string_view period_us);

struct CgroupCpuLimit {
  int cpus = 0;
  std::string file;  // the file that sets it (v1: the quota's)
  std::string text;  // what it holds ("200000 100000"; v1: "200000/100000")
};

// The tightest CPU quota over this process's cgroups (from /proc/self/cgroup) and their
// ancestors, v2 and v1; nullopt when none limits it. `root` is prepended to /proc and /sys
// (tests lay out a folder as they are).
[[nodiscard]] std::optional<CgroupCpuLimit> ReadCgroupCpuLimit(const std::string& root = "");

// The CPUs in this process's affinity mask (sched_getaffinity); hardware_concurrency when it
// cannot be read. At least 1.
[[nodiscard]] int AffinityCpus();

struct CpuBudget {
  int cpus = 1;        // at least 1
  std::string reason;  // how it was chosen, for the log
};

// min(AffinityCpus(), ReadCgroupCpuLimit()).
[[nodiscard]] CpuBudget DetectCpuBudget();

}  // namespace hl::worker
