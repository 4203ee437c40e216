// The scheduler's hyper-relation generation tasks (one of its managers, design 5): one per missing
// hyper-relation key and prior version cluster-wide, its state, the attempts at generating it and
// why it failed, and the room units waiting for it, released once when it ends.
#pragma once

#include <cstdint>
#include <deque>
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
  uint64_t prior_version = 0;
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

// A generation's h/ record in the journal: its prior version and encoded key.
struct HyperRecordKey {
  uint64_t prior_version = 0;
  std::string key;  // priors::HyperKey::Encode
  bool operator==(const HyperRecordKey&) const = default;
};

// Confined to its owner's thread (the scheduler's executor), like the scheduler.
//
// A generation that ended is kept, among the last `max_ended` ended ones, so that a room that
// reports its key missing from before the relation was stored waits for nothing (or fails with its
// error) instead of generating it again. Older ones are forgotten: the coordinator's memory and
// the journal's h/ records stay bounded whatever the history (a dataset of millions of rooms
// generates about one relation per new group). A room that needs a forgotten key finds its
// relation in the prior store, or (a failed one) has it generated again.
class HyperTaskRegistry {
 public:
  static constexpr size_t kMaxEndedKept = 4096;
  explicit HyperTaskRegistry(size_t max_ended = kMaxEndedKept) : max_ended_(max_ended) {}

  // Identifies the generation of `encoded_key` (priors::HyperKey::Encode) under `prior_version`.
  static std::string EntryKey(uint64_t prior_version, const std::string& encoded_key);

  // The generation of `key` under `prior_version`; a new one is pending and sets `*created`.
  // Pointers and references to generations are valid until the next Need, Ended or Restore.
  HyperTask& Need(const priors::HyperKey& key, uint64_t prior_version, bool* created);
  HyperTask* Find(const std::string& entry_key);
  // `entry_key` ended and its waiters are released: it joins the ended ones kept. Returns the
  // records of the generations forgotten to make room (their journal entries are to go).
  std::vector<HyperRecordKey> Ended(const std::string& entry_key);
  // Recovery: a generation the journal says ended, kept when it is of `prior_version` (as by
  // Ended: restore the records in the order they ended, HyperDoneRecord.end_sequence). Returns the
  // records to delete: this one when it is of another version, else those forgotten to make room.
  std::vector<HyperRecordKey> Restore(const hyperlayout::v1::HyperDoneRecord& record,
                                      uint64_t prior_version);

  size_t size() const { return tasks_.size(); }

 private:
  const size_t max_ended_;
  absl::flat_hash_map<std::string, HyperTask> tasks_;  // by EntryKey
  std::deque<std::string> ended_;  // entry keys of the ended generations kept, oldest first
};

}  // namespace hl::coordinator
