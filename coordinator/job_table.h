// The scheduler's jobs (one of its managers, design 5): each unfinished job's state by id, the
// little a finished job keeps in memory, the creation order clients list them in (paged, by
// owner), job numbering, and which finished jobs are due for deletion under the retention period.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/crowding_stats.h"
#include "coordinator/job_event_log.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "hyperlayout/v1/journal.pb.h"

namespace hl::coordinator {

struct EncodedRoom;

// A room unit of a job (scheduler.h): one (room, layout index).
// kParked: its result could not be journalled; it runs again once the journal can take it.
enum class UnitState { kOpen, kQueued, kWaitingHyper, kParked, kDone };
struct JobUnit {
  UnitState state = UnitState::kOpen;
  int attempts = 0;     // failed assignments (worker lost, lease expired)
  int hyper_waits = 0;  // times this unit was sent back for missing hyper-relations
  int rejections = 0;   // results of it rejected by CheckLayout
  int pending_keys = 0;
};

struct Job {
  std::string id;
  std::string owner;
  uint64_t listing = 0;  // its place in the creation order (JobTable); 0: not listed (ephemeral)
  hyperlayout::v1::JobOptions options;
  hyperlayout::v1::JobState state = hyperlayout::v1::JOB_RECEIVING;
  bool sealed = false;
  bool submitting = false;  // a submission stream is open
  // Counts the job's submissions (its creation, then each resume): rooms are taken only from the
  // newest one, while it is open (SubmissionMark).
  uint64_t submission = 0;
  std::string message;  // why the submission is not finished
  bool ephemeral = false;
  int layouts = 1;
  // The layout index of the job's first layout of each room: 0, except for the one-layout
  // ephemeral job of a LayoutRoom call asking for layout k, which lays out that one alone.
  int first_layout = 0;
  int max_attempts = 3;
  int shard_size = 16;
  int rooms = 0;  // received
  // Ephemeral jobs only (they are not journalled): their rooms.
  std::vector<std::shared_ptr<const EncodedRoom>> held_rooms;
  // Journalled jobs: rooms received and not yet dispatched, kept while the scheduler's room
  // window has space (room index -> room), and their bytes.
  absl::flat_hash_map<int, std::shared_ptr<const EncodedRoom>> window_rooms;
  size_t window_bytes = 0;
  std::vector<JobUnit> units;
  int64_t done = 0;
  int64_t failed = 0;
  int64_t hyper_generated = 0;
  int64_t rooms_waited = 0;
  int64_t reassignments = 0;
  int64_t created_unix_ms = 0;
  int64_t finished_unix_ms = 0;  // 0 while unfinished
  absl::Time started;
  CrowdingStats stats;
  std::shared_ptr<JobEventLog> log;
  absl::flat_hash_set<uint64_t> tasks;  // its live task ids
  std::function<void(const hyperlayout::v1::RoomResult&)> on_result;
  bool live_dirty = true;

  bool finished() const {
    return state == hyperlayout::v1::JOB_DONE || state == hyperlayout::v1::JOB_FAILED ||
           state == hyperlayout::v1::JOB_CANCELLED;
  }
  hyperlayout::v1::Progress Progress() const;
  // What clients see of the job.
  hyperlayout::v1::JobStatus Status() const;
  // Its journal record, written under the prior version `prior_version`.
  hyperlayout::v1::JobRecord Record(uint64_t prior_version) const;
};

// What a finished listed job keeps in memory: its owner (listing by owner), its state and when it
// finished (retention) and its place in the creation order; 24 bytes. Its status is the final
// status in its journal record (JobRecord.final_status), which the scheduler reads when asked.
struct FinishedJob {
  // What the journal's record of a finished job lacks, held in memory instead: rare (the write
  // of its final record failed, or recovery found the job damaged and does not rewrite it).
  struct Held {
    hyperlayout::v1::JobStatus status;
    // The record to write once the journal is writable again; null once written (or not to be
    // written: a damaged job's).
    std::unique_ptr<hyperlayout::v1::JobRecord> unwritten;
    // An event log holding events the journal lacks (a damaged job's summary): kept for as long
    // as the job.
    std::shared_ptr<JobEventLog> log;
  };

  uint32_t owner = 0;  // JobTable::OwnerOf
  hyperlayout::v1::JobState state = hyperlayout::v1::JOB_DONE;
  int64_t finished_unix_ms = 0;
  uint64_t listing = 0;  // Job::listing
};

// Limits on what clients (and the journal, read as untrusted bytes) set in JobOptions.
inline constexpr int kMaxAttempts = 100;
inline constexpr int kMaxShardSize = 100000;
inline constexpr int kMaxLayoutsPerRoom = 1000;

// InvalidArgument naming job `id` and the field unless `options` (their layouts per room,
// attempts, shard size and layout options) are within the limits a job takes.
[[nodiscard]] absl::Status CheckJobOptions(const std::string& id,
                                           const hyperlayout::v1::JobOptions& options);

// Confined to its owner's thread (the scheduler's executor), like the scheduler.
class JobTable {
 public:
  // The id of a new job: `requested` when it is free and valid, else "job-<n>" (ephemeral:
  // "unary-<n>") with the next free number when `requested` is empty. AlreadyExists for a used
  // id, InvalidArgument for one that cannot name journal keys. Numbers are never reused.
  [[nodiscard]] absl::StatusOr<std::string> NewId(const std::string& requested, bool ephemeral);

  // Takes `job`, replacing one of the same id; a listed job (not ephemeral) is appended to the
  // creation order (under its owner, which does not change).
  Job& Add(std::unique_ptr<Job> job, bool listed);
  // A listed job that finished before this start (recovery), appended to the creation order.
  void AddFinished(const std::string& id, const std::string& owner, hyperlayout::v1::JobState state,
                   int64_t finished_unix_ms);
  // A job not finished, or an ephemeral one; null for a finished or unknown one.
  Job* Find(const std::string& id);
  const Job* Find(const std::string& id) const;
  // A finished listed job; null for an unfinished or unknown one.
  FinishedJob* FindFinished(const std::string& id);
  const FinishedJob* FindFinished(const std::string& id) const;
  // Forgets an unlisted (ephemeral) job.
  void Erase(const std::string& id);

  // The listed job `job` finished and its summary is published (its tasks are gone): it leaves
  // memory, but for what FinishedJob keeps; `held` when the journal lacks its final status.
  void Finish(const Job& job, std::unique_ptr<FinishedJob::Held> held);
  const std::string& OwnerOf(const FinishedJob& job) const { return owners_[job.owner]; }
  // What finished job `id` holds that the journal lacks; null for most.
  FinishedJob::Held* HeldOf(const std::string& id) const;
  // Finished job `id` no longer holds anything (its record is written).
  void DropHeld(const std::string& id) { held_.erase(id); }
  // The event log clients of finished job `id` read, if one exists (held, or another client's).
  std::shared_ptr<JobEventLog> LogOf(const std::string& id) const;
  // `log` is what clients of finished job `id` read, while one does.
  void SetReader(const std::string& id, const std::shared_ptr<JobEventLog>& log);

  // The listed jobs' ids in creation order. Ids of jobs gone under retention may stay in it for
  // a while: Find and FindFinished answer null for them (or, for an id taken again, a job at
  // another place).
  const std::vector<std::string>& order() const { return order_; }
  // Up to `page_size` listed jobs' ids in creation order, from the job at place `start` on (0:
  // the first), of `owner` only unless it is empty; `*next` is the place to go on from (0: no
  // more). Places are never reused, so a page goes on where the last ended while jobs come and
  // go; a page of one owner's jobs costs its jobs, not every job.
  std::vector<std::string> Page(const std::string& owner, uint64_t start, size_t page_size,
                                uint64_t* next) const;
  // The id at place `listing` of the creation order; null when it has left it.
  const std::string* IdAt(uint64_t listing) const;
  // The place of listed job `id`; 0 for an unknown (or ephemeral) one.
  uint64_t PlaceOf(const std::string& id) const;
  // The jobs not finished (and the ephemeral ones), in no particular order.
  std::vector<Job*> Unfinished();
  // The finished jobs holding records the journal lacks (FinishedJob::Held::unwritten), by id.
  std::vector<std::pair<std::string, FinishedJob::Held*>> Unwritten();
  // Listed jobs of `owner` not yet finished (receiving or running).
  int ActiveJobs(const std::string& owner) const;
  // Of every owner.
  int ActiveJobs() const;

  // The finished listed jobs, in creation order, that finished `retain` or longer before `now`
  // and that no client is reading. At most once a second: an empty answer until a second has
  // passed since the last. None when `retain` is not positive.
  std::vector<std::string> DueForExpiry(absl::Time now, absl::Duration retain);
  // Deletes the finished jobs `ids` (their journal entries are gone).
  void Forget(const absl::flat_hash_set<std::string>& ids);

  // Jobs unfinished (and ephemeral), and finished.
  size_t size() const { return jobs_.size() + finished_.size(); }
  size_t unfinished() const { return jobs_.size(); }

 private:
  // Listed jobs receiving or running, of `owner` (every owner when null).
  int CountActive(const std::string* owner) const;
  uint32_t Intern(const std::string& owner);
  // Appends listed job `id` of `owner` to the creation order: its place.
  uint64_t List(const std::string& id, const std::string& owner);
  // The job at place `listing` is `id` and still known.
  bool Listed(uint64_t listing, const std::string& id) const;

  // No client reads finished job `id`.
  bool Unread(const std::string& id) const;

  absl::flat_hash_map<std::string, std::unique_ptr<Job>> jobs_;
  absl::flat_hash_map<std::string, FinishedJob> finished_;
  // Owners of finished jobs, each once (a few principals own many jobs); owners_[0] is "".
  std::vector<std::string> owners_{""};
  absl::flat_hash_map<std::string, uint32_t> owner_numbers_{{"", 0}};
  absl::flat_hash_map<std::string, std::unique_ptr<FinishedJob::Held>> held_;
  // Finished jobs' logs clients read; entries whose log is gone are dropped now and then.
  absl::flat_hash_map<std::string, std::weak_ptr<JobEventLog>> readers_;
  size_t readers_pruned_at_ = 0;
  // Listed jobs in creation order: places (ascending) and ids.
  std::vector<uint64_t> places_;
  std::vector<std::string> order_;
  uint64_t next_place_ = 1;
  size_t forgotten_ = 0;  // entries of forgotten jobs in order_
  // The places of each owner's listed jobs, ascending (owner "" has none: its jobs are listed
  // only among every job).
  absl::flat_hash_map<std::string, std::vector<uint64_t>> by_owner_;
  // The finished jobs' (finish time, id) in finish order, so that retention looks at the due
  // ones only; entries of forgotten jobs leave at the next DueForExpiry. Unsorted after recovery
  // (and after the clock stepped back) until the next DueForExpiry.
  std::deque<std::pair<int64_t, std::string>> finish_order_;
  bool finish_order_sorted_ = true;
  absl::Time next_expiry_ = absl::InfinitePast();  // retention runs at most once a second
  uint64_t next_number_ = 1;
};

}  // namespace hl::coordinator
