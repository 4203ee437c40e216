// The scheduler's hyper-relation generation tasks (one of its managers, design 5): one per missing
// hyper-relation key and prior version cluster-wide, its state, the attempts at generating it and
// why it failed, and the room units waiting for it, released once when it ends.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "core/priors/prior_types.h"
#include "hyperlayout/v1/journal.pb.h"

namespace hl::coordinator {

enum class HyperState { kPending, kDone, kFailed };
struct HyperTask {
  priors::HyperKey key;
  HyperState state = HyperState::kPending;
  int attempts = 0;  // failed assignments
  absl::Status error;
  std::vector<std::pair<std::string, int>> waiters;  // (job id, unit)

  // Room `unit` of job `job_id` waits for this generation.
  void Wait(const std::string& job_id, int unit) { waiters.emplace_back(job_id, unit); }
  // The jobs waiting for it, sorted, each once.
  std::vector<std::string> WaitingJobs() const;
  // An assignment of it failed (`why`): true when that was the `max_attempts`-th, and it then
  // failed with an error that says so.
  bool AssignmentFailed(int max_attempts, const char* why);
  // The worker's answer: done when `ok`, else failed with `error`.
  void End(bool ok, absl::Status why);
  // The waiters, taken: a second call returns none.
  std::vector<std::pair<std::string, int>> TakeWaiters();
};

// Confined to its owner's thread (the scheduler's executor), like the scheduler.
class HyperTaskRegistry {
 public:
  // Identifies the generation of `encoded_key` (priors::HyperKey::Encode) under `prior_version`.
  static std::string EntryKey(uint64_t prior_version, const std::string& encoded_key);

  // The generation of `key` under `prior_version`; a new one is pending and sets `*created`.
  // Pointers and references to generations are valid until the next Need or Restore.
  HyperTask& Need(const priors::HyperKey& key, uint64_t prior_version, bool* created);
  HyperTask* Find(const std::string& entry_key);
  // Recovery: a generation the journal says ended, if it is of `prior_version`.
  void Restore(const hyperlayout::v1::HyperDoneRecord& record, uint64_t prior_version);

  size_t size() const { return tasks_.size(); }

 private:
  absl::flat_hash_map<std::string, HyperTask> tasks_;  // by EntryKey
};

}  // namespace hl::coordinator
