// The coordinator's scheduling state machine (design 5): jobs split into shard tasks of room units
// and hyper-relation generation tasks, credit-based dispatch to workers, leases and heartbeats,
// re-assignment, max_attempts, dedupe of results by (room, layout index), one generation task per
// missing hyper-relation key and prior version, stats by crowding degree, and the journal.
//
// A room unit is one (room, layout index) of a job: unit = room_index * layouts_per_room +
// layout_index. Every unit ends with exactly one RoomResult event (a layout or an error), whatever
// happens to workers; results arriving for a unit that already has one are dropped.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/clock.h"
#include "coordinator/crowding_stats.h"
#include "coordinator/job_event_log.h"
#include "coordinator/journal.h"
#include "core/priors/prior_types.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "hyperlayout/v1/worker.pb.h"

namespace hl::coordinator {

struct SchedulerOptions {
  int shard_size = 16;                                  // room units per shard task
  int max_attempts = 3;                                 // assignments of a unit before it fails
  absl::Duration lease = absl::Seconds(60);             // a task's lease from assignment
  absl::Duration heartbeat_timeout = absl::Seconds(3);  // silence after which a worker is dead
  absl::Duration heartbeat_interval = absl::Milliseconds(250);  // asked of workers
  std::string store_address;  // told to workers; empty: the coordinator's own server
  // A finished job (DONE, FAILED, CANCELLED) is deleted from memory and the journal this long
  // after it finished, once no client is reading its events; zero keeps every job.
  absl::Duration retain = absl::Hours(24 * 7);
};

// A worker connection as the scheduler sees it. Implementations are thread-safe and must not
// block (the scheduler calls them on its executor).
class WorkerLink {
 public:
  virtual ~WorkerLink() = default;
  virtual void Send(hyperlayout::v1::CoordinatorMessage message) = 0;
  // Ends the connection (the worker was declared dead).
  virtual void Close() = 0;
};

// Renders the SK-format JSON of a laid-out room from the room's submitted SK text.
using SkRenderer = std::function<absl::StatusOr<std::string>(
    const std::string& sk_json, const hyperlayout::v1::RoomLayout& layout)>;

using WorkerId = uint64_t;

// The stats record of one result (`objects`: the room's object count).
layout::RoomRecord RecordOf(const hyperlayout::v1::RoomResult& result, int objects);

// A room as a job keeps it: encoded once (on the thread that received it), sent to workers as it
// is.
// What a worker's layout of a room must agree with (CheckLayout): a digest of the room's object
// ids and the bounds of its floor.
struct RoomShapeCheck {
  uint64_t object_ids_digest = 0;  // order-independent (a sum of per-id stable hashes)
  double min_x = 0, min_z = 0, max_x = 0, max_z = 0;
};
RoomShapeCheck ShapeCheckOf(const hyperlayout::v1::Room& room);

struct EncodedRoom {
  std::string id;
  int objects = 0;
  RoomShapeCheck check;
  hyperlayout::v1::JournalRoom entry;  // room (serialized, without sk_json), file, sk_json, check
};
// `*room` encoded: its sk_json (moved out of `*room`) apart, the rest of the room serialized.
EncodedRoom EncodeRoom(hyperlayout::v1::SubmitRoom* room);
// A room as the journal gave it back. DataLoss naming job and room when its bytes are no room.
[[nodiscard]] absl::StatusOr<EncodedRoom> DecodeRoom(const std::string& job_id, int room_index,
                                                     hyperlayout::v1::JournalRoom entry);

// InvalidArgument unless `layout` is a layout of `room`: its id, each of its objects exactly once,
// finite numbers, and every placed object within `margin_m` of the floor's bounds.
[[nodiscard]] absl::Status CheckLayout(const EncodedRoom& room,
                                       const hyperlayout::v1::RoomLayout& layout,
                                       double margin_m = 1.0);

// Confined to one thread (the coordinator's SerialExecutor): no method may be called concurrently.
//
// Memory holds what is in flight, the journal the rest: a job's rooms are read from the journal
// when their shard is dispatched and held by the task until its result, its events are served from
// the journal past a bounded tail (JobEventLog), and a finished job keeps only its final status.
class Scheduler {
 public:
  Scheduler(SchedulerOptions options, const Clock* clock, Journal* journal, SkRenderer render_sk);

  void set_prior_version(uint64_t version) { prior_version_ = version; }
  uint64_t prior_version() const { return prior_version_; }

  // Reloads jobs, results and generated hyper keys from the journal and re-queues every unit of an
  // unfinished job that has no result. Call once, before anything else.
  [[nodiscard]] absl::Status Recover();

  // --- Jobs (client API) ---
  // Creates a job (an id is assigned when options.job_id is empty). AlreadyExists for a used id.
  // `owner` is the principal that submits it (rpc/auth.h).
  [[nodiscard]] absl::StatusOr<std::string> CreateJob(const hyperlayout::v1::JobOptions& options,
                                                      const std::string& owner = "");
  // Ephemeral jobs are neither journalled nor listed; `on_result` sees each result (unary calls).
  [[nodiscard]] absl::StatusOr<std::string> CreateEphemeralJob(
      const hyperlayout::v1::JobOptions& options,
      std::function<void(const hyperlayout::v1::RoomResult&)> on_result);
  // Adds a room; when `validation` is not OK every unit of the room gets that error as its result.
  [[nodiscard]] absl::Status AddRoom(const std::string& job_id, EncodedRoom room,
                                     const absl::Status& validation);
  // No more rooms: the last partial shard is queued.
  [[nodiscard]] absl::Status SealJob(const std::string& job_id);
  // The job's submission stream ended without a half-close (client gone, stream broken, a
  // message that cannot be parsed): the job stays unsealed, so it never ends DONE with part of
  // its rooms; `why` is in its status until the submission is resumed.
  void SubmissionBroken(const std::string& job_id, const std::string& why);
  // Re-opens the submission of an unsealed job whose stream is not open (a client back after a
  // broken stream or a coordinator restart). Returns the rooms it has: the client sends the
  // rooms after them. FailedPrecondition when sealed, Aborted when a submission is open.
  [[nodiscard]] absl::StatusOr<int> ResumeSubmission(const std::string& job_id);
  [[nodiscard]] absl::StatusOr<hyperlayout::v1::JobStatus> CancelJob(const std::string& job_id);
  [[nodiscard]] absl::StatusOr<hyperlayout::v1::JobStatus> GetJob(const std::string& job_id) const;
  std::vector<hyperlayout::v1::JobStatus> ListJobs() const;
  // Up to `page_size` jobs from position `start` of the creation order, of `owner` only unless
  // it is empty; `*next` is the position to go on from (0: no more).
  std::vector<hyperlayout::v1::JobStatus> ListJobs(const std::string& owner, size_t start,
                                                   size_t page_size, size_t* next) const;
  // The principal that submitted a listed job; NotFound for an unknown or ephemeral job.
  [[nodiscard]] absl::StatusOr<std::string> JobOwner(const std::string& job_id) const;
  // Jobs of `owner` not yet finished (receiving or running).
  int ActiveJobs(const std::string& owner) const;
  [[nodiscard]] absl::StatusOr<std::shared_ptr<JobEventLog>> EventLog(
      const std::string& job_id) const;

  // --- Workers (worker protocol) ---
  void WorkerConnected(WorkerId id, const hyperlayout::v1::WorkerHello& hello, int credits,
                       std::shared_ptr<WorkerLink> link);
  void WorkerCredits(WorkerId id, int credits);
  void WorkerHeartbeat(WorkerId id, const hyperlayout::v1::Heartbeat& heartbeat);
  void WorkerResult(WorkerId id, hyperlayout::v1::TaskResult result);
  // The stream ended: its tasks are re-queued (or fail after max_attempts).
  void WorkerDisconnected(WorkerId id);

  // Expires leases and silent workers. Call periodically (the coordinator does every 100 ms).
  void Tick();

  // --- The journal ---
  // OK while every journal write succeeds; else the first failure. Until a retry (in Tick)
  // succeeds the scheduler takes no new job, room or cancel (UNAVAILABLE naming the failure) and
  // publishes no result it could not persist: such units wait and run again once it can. Sequence
  // numbers are therefore never reused.
  const absl::Status& journal_status() const { return journal_status_; }
  // journal_status() is not OK; readable from any thread.
  bool journal_failed() const { return journal_failed_.load(std::memory_order_acquire); }
  // Pushes progress and stats snapshots of running jobs to their event logs (every second).
  void PublishLive();

  // --- Dispatch benchmark ---
  // Queues `count` no-op tasks; noop_completed() counts their results.
  void AddNoopTasks(int count);
  int64_t noop_completed() const { return noop_completed_; }

  // Counters for tests and benchmarks.
  int64_t tasks_dispatched() const { return tasks_dispatched_; }
  int64_t hyper_tasks_created() const { return hyper_tasks_created_; }
  int64_t reassignments() const { return reassignments_; }
  // Tasks that came back stopped on an infrastructure error (re-queued, charged to no room).
  int64_t infrastructure_retries() const { return infrastructure_retries_; }
  size_t workers() const { return workers_.size(); }
  // Tasks currently held by worker `id` (assigned and not finished), -1 when unknown.
  int TasksHeldBy(WorkerId id) const;

 private:
  // kParked: its result could not be journalled; it runs again once the journal can take it.
  enum class UnitState { kOpen, kQueued, kWaitingHyper, kParked, kDone };
  struct Unit {
    UnitState state = UnitState::kOpen;
    int attempts = 0;     // failed assignments (worker lost, lease expired)
    int hyper_waits = 0;  // times this unit was sent back for missing hyper-relations
    int rejections = 0;   // results of it rejected by CheckLayout
    int pending_keys = 0;
  };
  struct Job {
    std::string id;
    std::string owner;
    hyperlayout::v1::JobOptions options;
    hyperlayout::v1::JobState state = hyperlayout::v1::JOB_RECEIVING;
    bool sealed = false;
    bool submitting = false;  // a submission stream is open
    std::string message;      // why the submission is not finished
    bool ephemeral = false;
    int layouts = 1;
    int max_attempts = 3;
    int shard_size = 16;
    int rooms = 0;  // received
    // Ephemeral jobs only (they are not journalled): their rooms.
    std::vector<std::shared_ptr<const EncodedRoom>> held_rooms;
    std::vector<Unit> units;
    std::vector<int> open_shard;  // units not yet in a task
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
    // Finished: units, stats and tasks are gone; StatusOf answers final_status.
    bool released = false;
    hyperlayout::v1::JobStatus final_status;
  };
  enum class TaskKind { kShard, kHyper, kNoop };
  struct Task {
    uint64_t id = 0;
    TaskKind kind = TaskKind::kShard;
    std::string job_id;
    std::vector<int> units;
    // rooms[i] is the room of units[i], read from the journal when the task is dispatched.
    std::vector<std::shared_ptr<const EncodedRoom>> rooms;
    std::string hyper_key;  // HyperKey::Encode()
    int attempt = 1;        // which assignment this is
    WorkerId worker = 0;    // 0: queued
    absl::Time lease_deadline;
  };
  enum class HyperState { kPending, kDone, kFailed };
  struct HyperEntry {
    priors::HyperKey key;
    HyperState state = HyperState::kPending;
    int attempts = 0;
    absl::Status error;
    std::vector<std::pair<std::string, int>> waiters;  // (job id, unit)
  };
  struct Worker {
    WorkerId id = 0;
    std::string name;
    int credits = 0;
    absl::flat_hash_set<uint64_t> tasks;
    absl::Time last_seen;
    hyperlayout::v1::CacheCounters cache;  // as of its last heartbeat
    std::shared_ptr<WorkerLink> link;
    int rejected = 0;  // its results that were not layouts of their rooms
  };

  absl::StatusOr<std::string> CreateJobInternal(const hyperlayout::v1::JobOptions& options,
                                                bool ephemeral);
  Job* FindJob(const std::string& id);
  const Job* FindJob(const std::string& id) const;
  hyperlayout::v1::JobStatus StatusOf(const Job& job) const;
  std::shared_ptr<JobEventLog> NewEventLog(const Job& job) const;
  // The job finished and its summary is published: everything but its status leaves memory (its
  // tasks still out are cancelled).
  void ReleaseFinishedJob(Job& job);
  // Room `room_index` of `job`: held (ephemeral jobs) or read from the journal.
  absl::StatusOr<std::shared_ptr<const EncodedRoom>> LoadRoom(const Job& job, int room_index) const;
  // Finishes `unit` with `error` when its room cannot be read, or parks it when the journal is
  // unavailable (it runs again once the journal is back).
  void RoomUnreadable(Job& job, int unit, const absl::Status& error);
  // Finishes `unit` with `error`, reading its room from the journal.
  void FailUnit(Job& job, int unit, const absl::Status& error);
  hyperlayout::v1::Progress ProgressOf(const Job& job) const;
  void JournalJob(const Job& job);
  // The job reached DONE, FAILED or CANCELLED now.
  void MarkFinished(Job& job) const;
  // Deletes the finished jobs older than options_.retain from memory and the journal.
  void ExpireFinishedJobs(absl::Time now);

  // Moves units into the job's open shard; full shards (all when `flush`) become queued tasks.
  void EnqueueUnits(Job& job, const std::vector<int>& units, bool flush);
  void FlushOpenShard(Job& job, bool all);
  uint64_t NewTask(TaskKind kind, const std::string& job_id, std::vector<int> units, bool front);
  void Dispatch();
  // Fills `out` from `task`, reading its rooms (into task.rooms); false when nothing is left to
  // send (its job went, or no room of it could be read).
  bool FillTask(Task& task, hyperlayout::v1::Task* out);
  // The assignment of `task_id` failed (worker lost, lease expired): units retry or fail.
  void FailAssignment(uint64_t task_id, const char* why);
  void RemoveTask(uint64_t task_id);
  // Counts a failed assignment for each unit not done: re-queued, or an error after max_attempts.
  void RetryUnits(Job& job, const Task& task, const std::vector<int>& units, absl::string_view why);
  static bool IsRetriable(const absl::Status& status);

  void SplitAtJobEnd(Task& task);
  void HandleUnitOutcome(Job& job, const EncodedRoom& room, hyperlayout::v1::UnitOutcome& outcome);
  void FinishUnit(Job& job, int unit, const EncodedRoom& room, hyperlayout::v1::RoomLayout* layout,
                  const absl::Status& error);
  void HandleHyperResult(const Task& task, const hyperlayout::v1::TaskResult& result);
  void ReleaseHyperWaiters(HyperEntry& entry);
  void MaybeFinishJob(Job& job);
  std::string HyperEntryKey(const std::string& encoded) const;
  hyperlayout::v1::JobRecord JobRecordOf(const Job& job) const;
  // Records a failed journal write; true when `write` is OK.
  bool Persisted(const absl::Status& write);
  // UNAVAILABLE naming the journal's failure (for requests refused while it lasts).
  absl::Status JournalUnavailable() const;
  // Resumes the journal, re-writes every job record, and re-queues the parked units.
  void RetryJournal();

  // Recovery: a job as its record says (options the journal should not hold go to `corrupt`).
  std::unique_ptr<Job> JobOfRecord(const hyperlayout::v1::JobRecord& record,
                                   std::map<std::string, std::string>* corrupt);
  // Reads the job's rooms, events and attempts: its rooms received, units done, stats and state;
  // a job whose entries are damaged fails (its reason in `corrupt`).
  void RecoverJobEntries(Job& job, const hyperlayout::v1::JobRecord& record,
                         std::map<std::string, std::string>* corrupt);
  // Re-queues the units of a recovered running job that have no result.
  void ResumeJob(Job& job);

  SchedulerOptions options_;
  const Clock* clock_;
  Journal* journal_;
  SkRenderer render_sk_;
  uint64_t prior_version_ = 0;

  absl::flat_hash_map<std::string, std::unique_ptr<Job>> jobs_;
  std::vector<std::string> job_order_;             // creation order, for ListJobs
  absl::Time next_expiry_ = absl::InfinitePast();  // retention runs at most once a second
  absl::flat_hash_map<uint64_t, Task> tasks_;
  std::deque<uint64_t> ready_;                          // queued task ids (stale ids are skipped)
  absl::flat_hash_map<std::string, HyperEntry> hyper_;  // by HyperEntryKey
  absl::flat_hash_map<WorkerId, Worker> workers_;
  std::vector<WorkerId> worker_order_;  // connection order: deterministic dispatch
  size_t next_worker_ = 0;
  uint64_t next_task_id_ = 1;
  uint64_t next_job_number_ = 1;

  int64_t tasks_dispatched_ = 0;
  int64_t hyper_tasks_created_ = 0;
  int64_t reassignments_ = 0;
  int64_t infrastructure_retries_ = 0;
  int64_t noop_completed_ = 0;

  absl::Status journal_status_;
  std::atomic<bool> journal_failed_{false};
  std::vector<std::pair<std::string, int>> parked_;  // (job, unit): results not persisted
  std::vector<std::string> unfinished_summaries_;    // jobs whose DONE summary was not persisted
};

}  // namespace hl::coordinator
