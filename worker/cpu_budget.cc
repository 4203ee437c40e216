#include "worker/cpu_budget.h"

#include <sched.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace hl::worker {
namespace {

// ceil(quota / period), at least 1; nullopt unless both are positive.
std::optional<int> CpusOfQuota(int64_t quota_us, int64_t period_us) {
  if (quota_us <= 0 || period_us <= 0) return std::nullopt;
  const int64_t cpus = (quota_us + period_us - 1) / period_us;
  return static_cast<int>(std::clamp<int64_t>(cpus, 1, 1 << 20));
}

// The first line of `path`, trimmed; nullopt when it cannot be read.
std::optional<std::string> ReadLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return std::nullopt;
  return std::string(absl::StripAsciiWhitespace(line));
}

// `dir`/`relative`, then each ancestor folder up to `dir` itself: a limit on a parent cgroup
// binds its children too.
std::vector<std::string> SelfAndAncestors(const std::string& dir, absl::string_view relative) {
  std::vector<std::string> parts = absl::StrSplit(relative, '/', absl::SkipEmpty());
  std::vector<std::string> out;
  while (true) {
    std::string path = dir;
    for (const std::string& p : parts) absl::StrAppend(&path, "/", p);
    out.push_back(path);
    if (parts.empty()) break;
    parts.pop_back();
  }
  return out;
}

void Tighten(std::optional<CgroupCpuLimit>* best, int cpus, std::string file, std::string text) {
  if (!*best || cpus < (*best)->cpus)
    *best = CgroupCpuLimit{cpus, std::move(file), std::move(text)};
}

}  // namespace

std::optional<int> CpusOfCpuMax(absl::string_view text) {
  std::vector<absl::string_view> fields =
      absl::StrSplit(absl::StripAsciiWhitespace(text), ' ', absl::SkipEmpty());
  if (fields.size() != 2) return std::nullopt;
  int64_t quota = 0, period = 0;
  if (!absl::SimpleAtoi(fields[0], &quota) || !absl::SimpleAtoi(fields[1], &period)) {
    return std::nullopt;  // "max": no limit
  }
  return CpusOfQuota(quota, period);
}

std::optional<int> CpusOfCfsQuota(absl::string_view quota_us, absl::string_view period_us) {
  int64_t quota = 0, period = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(quota_us), &quota) ||
      !absl::SimpleAtoi(absl::StripAsciiWhitespace(period_us), &period)) {
    return std::nullopt;
  }
  return CpusOfQuota(quota, period);  // -1: no limit
}

std::optional<CgroupCpuLimit> ReadCgroupCpuLimit(const std::string& root) {
  std::ifstream in(root + "/proc/self/cgroup");
  std::optional<CgroupCpuLimit> best;
  std::string line;
  while (std::getline(in, line)) {
    // "hierarchy-id:controllers:path"; v2 is "0::path".
    std::vector<std::string> fields = absl::StrSplit(line, absl::MaxSplits(':', 2));
    if (fields.size() != 3) continue;
    const std::string& path = fields[2];
    if (fields[0] == "0" && fields[1].empty()) {
      // Mounted at /sys/fs/cgroup, or at /sys/fs/cgroup/unified beside v1 controllers. Without a
      // cgroup namespace `path` may not exist under the mount, whose own files then apply.
      for (const char* mount : {"/sys/fs/cgroup", "/sys/fs/cgroup/unified"}) {
        for (const std::string& dir : SelfAndAncestors(root + mount, path)) {
          const std::string file = dir + "/cpu.max";
          const std::optional<std::string> text = ReadLine(file);
          if (!text) continue;
          if (std::optional<int> cpus = CpusOfCpuMax(*text)) Tighten(&best, *cpus, file, *text);
        }
      }
      continue;
    }
    const std::vector<absl::string_view> controllers = absl::StrSplit(fields[1], ',');
    if (std::find(controllers.begin(), controllers.end(), "cpu") == controllers.end()) continue;
    for (const std::string& mount : {absl::StrCat(root, "/sys/fs/cgroup/", fields[1]),
                                     absl::StrCat(root, "/sys/fs/cgroup/cpu")}) {
      for (const std::string& dir : SelfAndAncestors(mount, path)) {
        const std::optional<std::string> quota = ReadLine(dir + "/cpu.cfs_quota_us");
        const std::optional<std::string> period = ReadLine(dir + "/cpu.cfs_period_us");
        if (!quota || !period) continue;
        if (std::optional<int> cpus = CpusOfCfsQuota(*quota, *period)) {
          Tighten(&best, *cpus, dir + "/cpu.cfs_quota_us", absl::StrCat(*quota, "/", *period));
        }
      }
    }
  }
  return best;
}

int AffinityCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

CpuBudget DetectCpuBudget() {
  const int affinity = AffinityCpus();
  const std::optional<CgroupCpuLimit> limit = ReadCgroupCpuLimit();
  CpuBudget budget;
  if (limit && limit->cpus < affinity) {
    budget.cpus = limit->cpus;
    budget.reason = absl::StrCat("the cgroup CPU quota ", limit->text, " in ", limit->file,
                                 ", rounded up; ", affinity, " CPUs in the affinity mask");
  } else {
    budget.cpus = affinity;
    budget.reason = absl::StrCat("the CPUs in the affinity mask; ",
                                 limit ? absl::StrCat("the cgroup CPU quota ", limit->text, " in ",
                                                      limit->file, " allows ", limit->cpus)
                                       : std::string("no cgroup CPU quota"));
  }
  return budget;
}

}  // namespace hl::worker
