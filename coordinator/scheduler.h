// The coordinator's scheduling state machine (design 5): jobs split into shard tasks of room units
// and hyper-relation generation tasks, credit-based dispatch to workers, leases and heartbeats,
// re-assignment, max_attempts, dedupe of results by (room, layout index), one generation task per
// missing hyper-relation key and prior version, stats by crowding degree, and the journal.
//
// The state is kept by four managers on the one executor, each a class of its own: the jobs
// (JobTable), the tasks with the ready queue and the shard policy (TaskQueue), the workers with
// their credits, heartbeats and leases (WorkerRegistry), and the hyper-relation generations with
// their waiters (HyperTaskRegistry). The Scheduler composes them: what spans several of them
// (dispatch, results, re-assignment, the journal, recovery) is here, and calls them.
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
#include "coordinator/encoded_room.h"
#include "coordinator/hyper_registry.h"
#include "coordinator/job_event_log.h"
#include "coordinator/job_table.h"
#include "coordinator/journal.h"
#include "coordinator/task_queue.h"
#include "coordinator/worker_registry.h"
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
  // Rooms received and not yet dispatched are also kept in memory up to this many bytes (over
  // all jobs), so that dispatch need not read them back from the journal; past it, or once
  // dispatched, they are read from the journal. [Units: bytes]
  size_t room_window_bytes = size_t{16} << 20;
  // Ended hyper-relation generations kept in memory and the journal (HyperTaskRegistry).
  size_t max_ended_hyper = HyperTaskRegistry::kMaxEndedKept;
};

// Renders the SK-format JSON of a laid-out room from the room's submitted SK text.
using SkRenderer = std::function<absl::StatusOr<std::string>(
    const std::string& sk_json, const hyperlayout::v1::RoomLayout& layout)>;

// Room bytes of one shard task, at most (its first room always goes: one is at most 4 MB), and of
// one message to a worker, at most: well under gRPC's 64 MB message limit, which a shard of
// large rooms laid out many times (each unit carries its room) would otherwise pass.
inline constexpr size_t kMaxTaskBytes = size_t{16} << 20;
inline constexpr size_t kMaxWorkerMessageBytes = size_t{32} << 20;

// Where a batch of rooms comes from: the job's submission (Scheduler::Submission) that numbered
// them, and the job position of its first room.
struct SubmissionMark {
  uint64_t submission = 0;
  int first_index = 0;
};

// Confined to one thread (the coordinator's SerialExecutor): no method may be called concurrently.
//
// Memory holds what is in flight, the journal the rest: a job's rooms are read from the journal
// when their shard is dispatched (unless still in the bounded room window of rooms received and
// not yet dispatched) and held by the task until its result, its events are served from
// the journal past a bounded tail (JobEventLog), and a finished job keeps only its owner, state
// and finish time (FinishedJob): its status is read from its journal record.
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
  // With `first_layout` k, the job's layouts are those of indices k, k+1, ... of a job that laid
  // out every index (the same seeds), and its results are numbered so.
  [[nodiscard]] absl::StatusOr<std::string> CreateEphemeralJob(
      const hyperlayout::v1::JobOptions& options,
      std::function<void(const hyperlayout::v1::RoomResult&)> on_result, int first_layout = 0);
  // Adds a room; when `validation` is not OK every unit of the room gets that error as its result.
  [[nodiscard]] absl::Status AddRoom(const std::string& job_id, EncodedRoom room,
                                     const absl::Status& validation);
  // AddRoom of each room (validation[i] is rooms[i]'s), journalled in one write: all of them are
  // the job's, or (on an error) none.
  //
  // With `from` (a submission stream's rooms), they are taken only if that submission is the
  // job's newest, still open, and the job has exactly `from->first_index` rooms; otherwise they
  // are dropped with FailedPrecondition. So the batches a stream had posted behind one the
  // journal refused, or behind the stream's end, never land in another room's place: the client
  // resumes from JobStatus.rooms_received and sends them again.
  [[nodiscard]] absl::Status AddRooms(const std::string& job_id, std::vector<EncodedRoom> rooms,
                                      const std::vector<absl::Status>& validation,
                                      const SubmissionMark* from = nullptr);
  // The job's newest submission (see SubmissionMark); NotFound for an unknown job.
  [[nodiscard]] absl::StatusOr<uint64_t> Submission(const std::string& job_id) const;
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
  // Up to `page_size` jobs in creation order from the page token `token` (empty: the first), of
  // `owner` only unless it is empty; `*next_token` is the token of the next page (empty: no
  // more). A token names the next job's place and id ("<place>:<id>"): the page goes on at that
  // job also after a restart renumbered the places (JobTable::Page). InvalidArgument for a token
  // ListJobs did not give.
  [[nodiscard]] absl::StatusOr<std::vector<hyperlayout::v1::JobStatus>> ListJobs(
      const std::string& owner, const std::string& token, size_t page_size,
      std::string* next_token) const;
  // The principal that submitted a listed job; NotFound for an unknown or ephemeral job.
  [[nodiscard]] absl::StatusOr<std::string> JobOwner(const std::string& job_id) const;
  // Jobs of `owner` not yet finished (receiving or running).
  int ActiveJobs(const std::string& owner) const;
  // The event log of a job, for a client to stream. A finished job's is made when a client asks
  // (its events are in the journal) and kept while one reads it.
  [[nodiscard]] absl::StatusOr<std::shared_ptr<JobEventLog>> EventLog(const std::string& job_id);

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
  // Jobs whose state is in memory: unfinished ones (ephemeral included). A finished job keeps
  // only its FinishedJob.
  size_t unfinished_jobs() const { return jobs_.unfinished(); }
  // Tasks currently held by worker `id` (assigned and not finished), -1 when unknown.
  int TasksHeldBy(WorkerId id) const { return workers_.TasksHeldBy(id); }

 private:
  absl::StatusOr<std::string> CreateJobInternal(const hyperlayout::v1::JobOptions& options,
                                                bool ephemeral, const std::string& owner = "");
  std::shared_ptr<JobEventLog> NewEventLog(const std::string& job_id, bool ephemeral) const;
  // What clients see of listed job `job_id` (unfinished, or finished: its journal record's final
  // status), NotFound for an unknown one; the journal's error when it cannot be read.
  absl::StatusOr<hyperlayout::v1::JobStatus> StatusOf(const std::string& job_id) const;
  // Finished job `job_id`'s status: held, or its journal record's final status.
  absl::StatusOr<hyperlayout::v1::JobStatus> FinishedStatus(const std::string& job_id) const;
  // Sends a cancel for each of the job's tasks out on a worker and forgets all its tasks.
  void CancelTasks(Job& job);
  // The job finished and its summary is published: it leaves memory but for its FinishedJob (its
  // tasks still out are cancelled). `record`: whether the journal has the job's final record
  // (kWritten), could not take it (kUnwritten: it is held and written once the journal can), or is
  // not to have it (kDamaged: a damaged job, whose status and event log are held). `job` is gone
  // after.
  enum class FinalRecord { kWritten, kUnwritten, kDamaged };
  void ReleaseFinishedJob(Job& job, FinalRecord record);
  // Room `room_index` of `job`: held (ephemeral jobs), in the room window, or read from the
  // journal. `take`: it leaves the window (it is being dispatched).
  absl::StatusOr<std::shared_ptr<const EncodedRoom>> LoadRoom(Job& job, int room_index,
                                                              bool take = false);
  // Empties the job's part of the room window.
  void DropWindowRooms(Job& job);
  // Finishes `unit` with `error` when its room cannot be read, or parks it when the journal is
  // unavailable (it runs again once the journal is back).
  void RoomUnreadable(Job& job, int unit, const absl::Status& error);
  // Finishes `unit` with `error`, reading its room from the journal.
  void FailUnit(Job& job, int unit, const absl::Status& error);
  // False when the journal did not take it.
  bool JournalJob(const Job& job);
  // The job reached DONE, FAILED or CANCELLED now.
  void MarkFinished(Job& job) const;
  // Deletes the finished jobs older than options_.retain from memory and the journal.
  void ExpireFinishedJobs(absl::Time now);

  // Moves units into the job's open shard; full shards (all when `flush`) become queued tasks.
  void EnqueueUnits(Job& job, const std::vector<int>& units, bool flush);
  void FlushOpenShard(Job& job, bool all);
  // The shard tasks `ids` of `job`, just made from its open shard: their units are queued and the
  // job adopts them.
  void QueueShards(Job& job, const std::vector<uint64_t>& ids);
  // The new shard task `id` is the job's: its attempt is one more than its units' most.
  void AdoptShardTask(Job& job, uint64_t id);
  // Queues (at the front) the generation of hyper-relation `entry_key` as its `attempt`-th.
  void NewHyperTask(const std::string& entry_key, int attempt);
  void Dispatch();
  // Fills `out` from `task`, reading its rooms (into task.rooms); false when nothing is left to
  // send (its job went, or no room of it could be read). A shard whose rooms pass kMaxTaskBytes
  // keeps its first units up to there; the others go into `*overflow` (for a task of their own).
  bool FillTask(Task& task, hyperlayout::v1::Task* out, std::vector<int>* overflow);
  // The assignment of `task_id` failed (worker lost, lease expired): units retry or fail.
  void FailAssignment(uint64_t task_id, const char* why);
  // Forgets the task, and its lease and its job's hold on it.
  void RemoveTask(uint64_t task_id);
  // Counts a failed assignment for each unit not done: re-queued, or an error after max_attempts.
  void RetryUnits(Job& job, const Task& task, const std::vector<int>& units, absl::string_view why);
  static bool IsRetriable(const absl::Status& status);

  void HandleShardResult(WorkerId id, const Task& task, hyperlayout::v1::TaskResult& result,
                         bool* disconnect);
  // Each unit's outcome in `result`, and the units it did not answer.
  void HandleShardOutcomes(WorkerId id, Job* job, const Task& task,
                           hyperlayout::v1::TaskResult& result, bool* disconnect);
  void HandleUnitOutcome(Job& job, const EncodedRoom& room, hyperlayout::v1::UnitOutcome& outcome);
  void FinishUnit(Job& job, int unit, const EncodedRoom& room, hyperlayout::v1::RoomLayout* layout,
                  const absl::Status& error);
  // A room's result, made but not yet journalled and published.
  struct PendingResult {
    int unit = 0;
    hyperlayout::v1::JobEvent event;
    bool ok = false;
    layout::RoomRecord record;
  };
  // While one is open, the results FinishUnit makes for its job wait in it, and are journalled
  // in one write and published together when it closes (a shard's results: one log append, and
  // one wake-up of the job's streams, instead of one per room).
  class ResultBatch {
   public:
    ResultBatch(Scheduler* scheduler, Job& job);
    ~ResultBatch();
    ResultBatch(const ResultBatch&) = delete;
    ResultBatch& operator=(const ResultBatch&) = delete;

   private:
    friend class Scheduler;
    Scheduler* scheduler_;
    Job& job_;
    ResultBatch* outer_;
    std::vector<PendingResult> results_;
  };
  // Journals `results` (numbered after the job's last event) and publishes them; when the
  // journal cannot take them, their units are parked and run again once it can.
  void PublishResults(Job& job, std::vector<PendingResult> results);
  // Adds a room the journal holds (or, ephemeral, needs not) to the job.
  void AcceptRoom(Job& job, EncodedRoom room, const absl::Status& validation);
  void HandleHyperResult(const Task& task, const hyperlayout::v1::TaskResult& result);
  // A generation ended (done or failed): its waiters go on, and the registry keeps it among the
  // last ended ones (the journal records of those it forgets are deleted).
  void EndHyper(HyperTask& hyper, const std::string& entry_key);
  void ReleaseHyperWaiters(HyperTask& hyper);
  void DeleteHyperRecords(const std::vector<HyperRecordKey>& records);
  void MaybeFinishJob(Job& job);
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

  // The managers.
  JobTable jobs_;
  TaskQueue tasks_;
  WorkerRegistry workers_;
  HyperTaskRegistry hyper_;
  uint64_t hyper_ended_ = 0;  // generations ended, the last one's HyperDoneRecord.end_sequence

  int64_t tasks_dispatched_ = 0;
  int64_t hyper_tasks_created_ = 0;
  int64_t reassignments_ = 0;
  int64_t infrastructure_retries_ = 0;
  int64_t noop_completed_ = 0;

  absl::Status journal_status_;
  std::atomic<bool> journal_failed_{false};
  std::vector<std::pair<std::string, int>> parked_;  // (job, unit): results not persisted
  std::vector<std::string> unfinished_summaries_;    // jobs whose DONE summary was not persisted
  ResultBatch* result_batch_ = nullptr;              // the innermost open one
  size_t window_bytes_ = 0;                          // held in the jobs' room windows
};

}  // namespace hl::coordinator
