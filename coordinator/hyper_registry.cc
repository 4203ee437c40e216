#include "coordinator/hyper_registry.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/base/map_util.h"

namespace hl::coordinator {

std::vector<std::string> HyperTask::WaitingJobs() const {
  std::vector<std::string> jobs;
  for (const auto& [job_id, unit] : waiters) jobs.push_back(job_id);
  std::sort(jobs.begin(), jobs.end());
  jobs.erase(std::unique(jobs.begin(), jobs.end()), jobs.end());
  return jobs;
}

bool HyperTask::AssignmentFailed(int max_attempts, const char* why) {
  if (++attempts < max_attempts) return false;
  state = HyperState::kFailed;
  error = absl::UnavailableError(absl::StrCat("hyper-relation '", key.Encode(),
                                              "': generation gave up after ", attempts,
                                              " attempts (", why, ")"));
  return true;
}

void HyperTask::End(bool ok, absl::Status why) {
  state = ok ? HyperState::kDone : HyperState::kFailed;
  error = std::move(why);
}

std::vector<std::pair<std::string, int>> HyperTask::TakeWaiters() {
  std::vector<std::pair<std::string, int>> taken;
  taken.swap(waiters);
  return taken;
}

std::string HyperTaskRegistry::EntryKey(uint64_t prior_version, const std::string& encoded_key) {
  return absl::StrCat(prior_version, "/", encoded_key);
}

HyperTask& HyperTaskRegistry::Need(const priors::HyperKey& key, uint64_t prior_version,
                                   bool* created) {
  auto [it, inserted] = tasks_.try_emplace(EntryKey(prior_version, key.Encode()));
  if (inserted) {
    it->second.key = key;
    it->second.prior_version = prior_version;
  }
  *created = inserted;
  return it->second;
}

HyperTask* HyperTaskRegistry::Find(const std::string& entry_key) {
  return base::FindOrNull(tasks_, entry_key);
}

std::vector<HyperRecordKey> HyperTaskRegistry::Ended(const std::string& entry_key) {
  std::vector<HyperRecordKey> forgotten;
  if (!tasks_.contains(entry_key)) return forgotten;
  ended_.push_back(entry_key);
  while (ended_.size() > max_ended_) {
    auto it = tasks_.find(ended_.front());
    ended_.pop_front();
    // Defensive: an ended generation stays ended (Need keeps its state), so each is here once.
    if (it == tasks_.end() || it->second.state == HyperState::kPending) continue;
    forgotten.push_back({it->second.prior_version, it->second.key.Encode()});
    tasks_.erase(it);
  }
  return forgotten;
}

std::vector<HyperRecordKey> HyperTaskRegistry::Restore(
    const hyperlayout::v1::HyperDoneRecord& record, uint64_t prior_version) {
  if (record.prior_version() != prior_version) {
    return {HyperRecordKey{record.prior_version(), record.key()}};
  }
  const std::string entry_key = EntryKey(prior_version, record.key());
  HyperTask& task = tasks_[entry_key];
  const std::string& encoded = record.key();
  const size_t bar = encoded.find('|');
  std::vector<std::string> secondaries;
  if (bar != std::string::npos && bar + 1 < encoded.size()) {
    secondaries = absl::StrSplit(encoded.substr(bar + 1), ',');
  }
  task.key = priors::HyperKey::Make(encoded.substr(0, bar), std::move(secondaries));
  task.prior_version = prior_version;
  task.state = record.ok() ? HyperState::kDone : HyperState::kFailed;
  if (!record.ok()) task.error = absl::UnavailableError(record.error());
  return Ended(entry_key);
}

}  // namespace hl::coordinator
