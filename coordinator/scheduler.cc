#include "coordinator/scheduler.h"

#include <algorithm>
#include <limits>
#include <map>
#include <utility>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "codec/codec.h"
#include "coordinator/room_intake.h"
#include "core/base/random.h"
#include "core/layout/in_process.h"
#include "spdlog/spdlog.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

namespace {

// Rejected results (CheckLayout) of one unit before it fails.
constexpr int kMaxRejections = 5;

// The longest error message a result carries (longer ones are clipped). [bytes]
constexpr size_t kMaxResultErrorBytes = 4096;

// What a room costs the room window: its encoded bytes and the struct around them.
size_t WindowBytesOf(const EncodedRoom& room) {
  return sizeof(EncodedRoom) + room.id.size() + room.entry.room().size() +
         room.entry.sk_json().size() + room.entry.file().size();
}

// The room behind a unit: room_index = unit / layouts, layout_index = unit % layouts.
struct UnitRef {
  int room_index;
  int layout_index;
};
UnitRef RefOf(int unit, int layouts) { return {unit / layouts, unit % layouts}; }

}  // namespace

Scheduler::Scheduler(SchedulerOptions options, const Clock* clock, Journal* journal,
                     SkRenderer render_sk)
    : options_(std::move(options)),
      clock_(clock),
      journal_(journal),
      render_sk_(std::move(render_sk)),
      workers_({.lease = options_.lease, .heartbeat_timeout = options_.heartbeat_timeout}, clock),
      hyper_(options_.max_ended_hyper) {}

// ---------------------------------------------------------------------------------------------
// Jobs

absl::StatusOr<std::string> Scheduler::CreateJob(const v1::JobOptions& options,
                                                 const std::string& owner) {
  if (journal_failed()) return JournalUnavailable();
  return CreateJobInternal(options, /*ephemeral=*/false, owner);
}

absl::StatusOr<std::string> Scheduler::CreateEphemeralJob(
    const v1::JobOptions& options, std::function<void(const v1::RoomResult&)> on_result,
    int first_layout) {
  absl::StatusOr<std::string> id = CreateJobInternal(options, /*ephemeral=*/true);
  if (!id.ok()) return id;
  Job& job = *jobs_.Find(*id);
  job.on_result = std::move(on_result);
  job.first_layout = first_layout;
  return id;
}

absl::StatusOr<std::string> Scheduler::CreateJobInternal(const v1::JobOptions& options,
                                                         bool ephemeral, const std::string& owner) {
  absl::StatusOr<std::string> id = jobs_.NewId(options.job_id(), ephemeral);
  if (!id.ok()) return id;
  if (absl::Status valid = CheckJobOptions(*id, options); !valid.ok()) return valid;
  auto job = std::make_unique<Job>();
  job->id = *id;
  job->owner = owner;
  job->options = options;
  job->options.set_job_id(*id);
  job->ephemeral = ephemeral;
  job->layouts = std::max(1, options.layouts_per_room());
  job->max_attempts = options.max_attempts() > 0 ? options.max_attempts() : options_.max_attempts;
  job->shard_size = options.shard_size() > 0 ? options.shard_size() : options_.shard_size;
  job->started = clock_->Now();
  job->created_unix_ms = absl::ToUnixMillis(absl::Now());
  job->log = NewEventLog(job->id, ephemeral);
  job->submitting = true;
  job->submission = 1;
  Job& added = jobs_.Add(std::move(job), /*listed=*/!ephemeral);
  if (!ephemeral) JournalJob(added);
  return id;
}

absl::Status Scheduler::AddRoom(const std::string& job_id, EncodedRoom room,
                                const absl::Status& validation) {
  std::vector<EncodedRoom> rooms;
  rooms.push_back(std::move(room));
  return AddRooms(job_id, std::move(rooms), {validation});
}

namespace {

absl::Status NotFound(const std::string& job_id) {
  return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
}

absl::Status TakesNoMoreRooms(const std::string& job_id) {
  return absl::FailedPreconditionError(absl::StrCat("job '", job_id, "' takes no more rooms"));
}

}  // namespace

absl::StatusOr<uint64_t> Scheduler::Submission(const std::string& job_id) const {
  const Job* job = jobs_.Find(job_id);
  if (!job) return jobs_.FindFinished(job_id) ? TakesNoMoreRooms(job_id) : NotFound(job_id);
  return job->submission;
}

absl::Status Scheduler::AddRooms(const std::string& job_id, std::vector<EncodedRoom> rooms,
                                 const std::vector<absl::Status>& validation,
                                 const SubmissionMark* from) {
  Job* job = jobs_.Find(job_id);
  if (!job) return jobs_.FindFinished(job_id) ? TakesNoMoreRooms(job_id) : NotFound(job_id);
  if (job->sealed) return TakesNoMoreRooms(job_id);
  if (job->state == v1::JOB_CANCELLED) return absl::OkStatus();
  if (from != nullptr && (!job->submitting || from->submission != job->submission ||
                          from->first_index != job->rooms)) {
    return absl::FailedPreconditionError(absl::StrCat(
        "job '", job_id, "': ", rooms.size(), " rooms from position ", from->first_index,
        " of a submission that stopped are dropped (the job has ", job->rooms, ")"));
  }
  // Unit indices (room index x layouts + layout index) are ints: a job holds at most that many.
  const int most = std::numeric_limits<int>::max() / job->layouts;
  const size_t fit = std::min(rooms.size(), static_cast<size_t>(std::max(0, most - job->rooms)));
  const int first_index = job->rooms;
  if (!job->ephemeral && fit > 0) {
    // A room the journal lacks is not the job's: the submission stops, to be resumed from the
    // rooms the job has (JobStatus.rooms_received) once the journal is writable.
    std::vector<const v1::JournalRoom*> entries;
    entries.reserve(fit);
    for (size_t i = 0; i < fit; ++i) entries.push_back(&rooms[i].entry);
    if (journal_failed() || !Persisted(journal_->PutRooms(job_id, first_index, entries))) {
      if (job->submitting) {
        job->submitting = false;
        job->message = absl::StrCat("the journal could not store room ", first_index,
                                    "; resume the submission from there");
      }
      return JournalUnavailable();
    }
  }
  {
    ResultBatch batch(this, *job);  // the rooms that failed validation: their results at once
    for (size_t i = 0; i < fit; ++i) AcceptRoom(*job, std::move(rooms[i]), validation[i]);
  }
  Dispatch();
  if (fit < rooms.size()) {
    return absl::ResourceExhaustedError(
        absl::StrCat("job '", job_id, "': more rooms than a job holds (", most, ")"));
  }
  return absl::OkStatus();
}

void Scheduler::AcceptRoom(Job& job, EncodedRoom room, const absl::Status& validation) {
  const int room_index = job.rooms++;
  std::shared_ptr<const EncodedRoom> held = std::make_shared<const EncodedRoom>(std::move(room));
  if (job.ephemeral) {
    job.held_rooms.push_back(held);
  } else if (validation.ok()) {
    const size_t bytes = WindowBytesOf(*held);
    if (window_bytes_ + bytes <= options_.room_window_bytes) {
      job.window_rooms.emplace(room_index, held);
      job.window_bytes += bytes;
      window_bytes_ += bytes;
    }
  }
  std::vector<int> units;
  for (int l = 0; l < job.layouts; ++l) {
    job.units.emplace_back();
    units.push_back(room_index * job.layouts + l);
  }
  job.live_dirty = true;
  if (!validation.ok()) {
    for (int unit : units) FinishUnit(job, unit, *held, nullptr, validation);
    return;
  }
  if (job.state == v1::JOB_RECEIVING) job.state = v1::JOB_RUNNING;
  EnqueueUnits(job, units, /*flush=*/false);
}

absl::Status Scheduler::SealJob(const std::string& job_id) {
  Job* job = jobs_.Find(job_id);
  if (!job) return jobs_.FindFinished(job_id) ? absl::OkStatus() : NotFound(job_id);
  if (job->sealed) return absl::OkStatus();
  if (!job->ephemeral && journal_failed()) return JournalUnavailable();
  if (!job->ephemeral && !job->submitting) {
    // The submission was stopped (a room the journal could not store): sealing now would drop
    // the rooms after it.
    return absl::UnavailableError(absl::StrCat("job '", job_id, "': ", job->message));
  }
  job->sealed = true;
  job->submitting = false;
  job->message.clear();
  if (job->state == v1::JOB_RECEIVING) job->state = v1::JOB_RUNNING;
  FlushOpenShard(*job, /*all=*/true);
  if (!job->ephemeral) JournalJob(*job);
  MaybeFinishJob(*job);
  Dispatch();
  return absl::OkStatus();
}

void Scheduler::SubmissionBroken(const std::string& job_id, const std::string& why) {
  Job* job = jobs_.Find(job_id);
  if (!job || job->sealed) return;
  job->submitting = false;
  job->message = why;
  if (!job->ephemeral) JournalJob(*job);
}

absl::StatusOr<int> Scheduler::ResumeSubmission(const std::string& job_id) {
  Job* job = jobs_.Find(job_id);
  if (job == nullptr && jobs_.FindFinished(job_id) != nullptr) {
    absl::StatusOr<v1::JobStatus> status = FinishedStatus(job_id);
    return absl::FailedPreconditionError(
        absl::StrCat("job '", job_id, "': its submission is finished",
                     status.ok() ? absl::StrCat(" (", status->rooms_received(), " rooms)") : ""));
  }
  if (!job) return NotFound(job_id);
  if (job->sealed) {
    return absl::FailedPreconditionError(
        absl::StrCat("job '", job_id, "': its submission is finished (", job->rooms, " rooms)"));
  }
  if (job->submitting) {
    return absl::AbortedError(
        absl::StrCat("job '", job_id, "': another submission stream is open for it"));
  }
  if (journal_failed()) return JournalUnavailable();
  job->submitting = true;
  ++job->submission;
  job->message.clear();
  return job->rooms;
}

absl::StatusOr<v1::JobStatus> Scheduler::CancelJob(const std::string& job_id) {
  Job* job = jobs_.Find(job_id);
  if (job == nullptr && jobs_.FindFinished(job_id) != nullptr) return FinishedStatus(job_id);
  if (!job) return NotFound(job_id);
  if (job->finished()) return job->Status();
  if (journal_failed() && !job->ephemeral) return JournalUnavailable();
  job->state = v1::JOB_CANCELLED;
  job->sealed = true;
  tasks_.DropOpenShard(job->id);
  CancelTasks(*job);
  v1::JobEvent event;
  auto* summary = event.mutable_summary();
  summary->set_state(v1::JOB_CANCELLED);
  *summary->mutable_progress() = job->Progress();
  *summary->mutable_stats() = job->stats.Snapshot();
  summary->set_hyper_generated(job->hyper_generated);
  summary->set_rooms_waited_for_hyper(job->rooms_waited);
  summary->set_wall_seconds(absl::ToDoubleSeconds(clock_->Now() - job->started));
  summary->set_message("cancelled");
  event.set_sequence(job->log->last_sequence() + 1);
  MarkFinished(*job);
  if (!job->ephemeral) (void)Persisted(journal_->PutEvent(job->id, event));
  job->log->Append(std::move(event));
  v1::JobStatus status = job->Status();
  if (job->ephemeral) {
    jobs_.Erase(job_id);
    return status;
  }
  ReleaseFinishedJob(*job, JournalJob(*job) ? FinalRecord::kWritten : FinalRecord::kUnwritten);
  return status;
}

absl::StatusOr<v1::JobStatus> Scheduler::GetJob(const std::string& job_id) const {
  return StatusOf(job_id);
}

absl::StatusOr<v1::JobStatus> Scheduler::StatusOf(const std::string& job_id) const {
  if (const Job* job = jobs_.Find(job_id)) {
    if (job->ephemeral) return NotFound(job_id);
    return job->Status();
  }
  if (jobs_.FindFinished(job_id) != nullptr) return FinishedStatus(job_id);
  return NotFound(job_id);
}

absl::StatusOr<v1::JobStatus> Scheduler::FinishedStatus(const std::string& job_id) const {
  if (const FinishedJob::Held* held = jobs_.HeldOf(job_id)) return held->status;
  absl::StatusOr<v1::JobRecord> record = journal_->GetJob(job_id);
  if (!record.ok()) {
    const absl::Status& error = record.status();
    if (!absl::IsNotFound(error)) return error;
    return absl::DataLossError(absl::StrCat("journal: finished job '", job_id, "' has no record"));
  }
  if (!record->has_final_status()) {
    return absl::DataLossError(
        absl::StrCat("journal: the record of finished job '", job_id, "' has no final status"));
  }
  return std::move(*record->mutable_final_status());
}

std::vector<v1::JobStatus> Scheduler::ListJobs() const {
  std::string next;
  return *ListJobs("", "", jobs_.order().size(), &next);
}

absl::StatusOr<std::vector<v1::JobStatus>> Scheduler::ListJobs(const std::string& owner,
                                                               const std::string& token,
                                                               size_t page_size,
                                                               std::string* next_token) const {
  uint64_t start = 0;
  if (!token.empty()) {
    const std::pair<std::string, std::string> parts =
        absl::StrSplit(token, absl::MaxSplits(':', 1));
    if (!absl::SimpleAtoi(parts.first, &start)) {
      return absl::InvalidArgumentError(absl::StrCat("page_token: '",
                                                     absl::CHexEscape(token.substr(0, 64)),
                                                     "' is not a token ListJobs gave"));
    }
    // The place stands unless it is no longer that job's (a restart renumbered the places).
    const std::string* there = jobs_.IdAt(start);
    if (const uint64_t place = jobs_.PlaceOf(parts.second);
        place > 0 && (there == nullptr || *there != parts.second)) {
      start = place;
    }
  }
  uint64_t next = 0;
  std::vector<v1::JobStatus> out;
  for (const std::string& id : jobs_.Page(owner, start, page_size, &next)) {
    absl::StatusOr<v1::JobStatus> status = StatusOf(id);
    if (status.ok()) {
      out.push_back(*std::move(status));
      continue;
    }
    // A finished job whose record cannot be read is listed with what memory has, and why.
    const FinishedJob* finished = jobs_.FindFinished(id);
    v1::JobStatus& partial = out.emplace_back();
    partial.set_job_id(id);
    if (finished != nullptr) {
      partial.set_owner(jobs_.OwnerOf(*finished));
      partial.set_state(finished->state);
    }
    partial.set_message(status.status().ToString());
  }
  next_token->clear();
  if (next > 0) *next_token = absl::StrCat(next, ":", *jobs_.IdAt(next));
  return out;
}

absl::StatusOr<std::string> Scheduler::JobOwner(const std::string& job_id) const {
  if (const Job* job = jobs_.Find(job_id); job && !job->ephemeral) return job->owner;
  if (const FinishedJob* finished = jobs_.FindFinished(job_id)) return jobs_.OwnerOf(*finished);
  return NotFound(job_id);
}

int Scheduler::ActiveJobs(const std::string& owner) const { return jobs_.ActiveJobs(owner); }

absl::StatusOr<std::shared_ptr<JobEventLog>> Scheduler::EventLog(const std::string& job_id) {
  if (const Job* job = jobs_.Find(job_id)) return job->log;
  if (jobs_.FindFinished(job_id) == nullptr) return NotFound(job_id);
  if (std::shared_ptr<JobEventLog> log = jobs_.LogOf(job_id)) return log;
  absl::StatusOr<v1::JobStatus> status = FinishedStatus(job_id);
  if (!status.ok()) return status.status();
  std::shared_ptr<JobEventLog> log = NewEventLog(job_id, /*ephemeral=*/false);
  log->ResumeAt(status->last_sequence(), /*closed=*/true);
  jobs_.SetReader(job_id, log);
  return log;
}

std::shared_ptr<JobEventLog> Scheduler::NewEventLog(const std::string& job_id,
                                                    bool ephemeral) const {
  if (ephemeral) return std::make_shared<JobEventLog>();
  return std::make_shared<JobEventLog>(
      [journal = journal_, id = job_id](uint64_t from, size_t max) {
        return journal->ReadEvents(id, from, max);
      });
}

void Scheduler::CancelTasks(Job& job) {
  std::vector<uint64_t> live(job.tasks.begin(), job.tasks.end());
  std::sort(live.begin(), live.end());
  for (uint64_t id : live) {
    const Task* task = tasks_.Find(id);
    if (task == nullptr) continue;
    if (task->worker != 0) {
      v1::CoordinatorMessage message;
      message.add_cancels()->set_task_id(id);
      workers_.Send(task->worker, std::move(message));
    }
    RemoveTask(id);
  }
}

void Scheduler::DropWindowRooms(Job& job) {
  window_bytes_ -= job.window_bytes;
  job.window_bytes = 0;
  job.window_rooms = {};
}

void Scheduler::ReleaseFinishedJob(Job& job, FinalRecord record) {
  DropWindowRooms(job);
  CancelTasks(job);
  tasks_.DropOpenShard(job.id);
  job.log->ReleaseTail();
  std::unique_ptr<FinishedJob::Held> held;
  if (record != FinalRecord::kWritten) {
    held = std::make_unique<FinishedJob::Held>();
    held->status = job.Status();
    if (record == FinalRecord::kUnwritten) {
      held->unwritten = std::make_unique<v1::JobRecord>(job.Record(prior_version_));
    } else {
      held->log = job.log;
    }
  }
  jobs_.Finish(job, std::move(held));
}

absl::StatusOr<std::shared_ptr<const EncodedRoom>> Scheduler::LoadRoom(Job& job, int room_index,
                                                                       bool take) {
  if (auto held = job.window_rooms.find(room_index); held != job.window_rooms.end()) {
    std::shared_ptr<const EncodedRoom> room = held->second;
    if (take) {
      const size_t bytes = WindowBytesOf(*room);
      job.window_bytes -= bytes;
      window_bytes_ -= bytes;
      job.window_rooms.erase(held);
    }
    return room;
  }
  if (job.ephemeral) {
    if (room_index < 0 || room_index >= static_cast<int>(job.held_rooms.size())) {
      return absl::NotFoundError(absl::StrCat("job '", job.id, "' has no room ", room_index));
    }
    return job.held_rooms[room_index];
  }
  absl::StatusOr<v1::JournalRoom> entry = journal_->GetRoom(job.id, room_index);
  if (!entry.ok()) return entry.status();
  absl::StatusOr<EncodedRoom> room = DecodeRoom(job.id, room_index, *std::move(entry));
  if (!room.ok()) return room.status();
  return std::make_shared<const EncodedRoom>(*std::move(room));
}

void Scheduler::RoomUnreadable(Job& job, int unit, const absl::Status& error) {
  if (absl::IsUnavailable(error) || absl::IsResourceExhausted(error)) {
    // The journal cannot be read now: the unit waits for it like an unpersisted result.
    (void)Persisted(error);
    job.units[unit].state = UnitState::kParked;
    parked_.emplace_back(job.id, unit);
    return;
  }
  EncodedRoom unknown;
  unknown.id = absl::StrCat("#", RefOf(unit, job.layouts).room_index);
  FinishUnit(job, unit, unknown, nullptr, error);
}

void Scheduler::FailUnit(Job& job, int unit, const absl::Status& error) {
  absl::StatusOr<std::shared_ptr<const EncodedRoom>> room =
      LoadRoom(job, RefOf(unit, job.layouts).room_index);
  if (!room.ok()) {
    RoomUnreadable(job, unit, room.status());
    return;
  }
  FinishUnit(job, unit, **room, nullptr, error);
}

bool Scheduler::JournalJob(const Job& job) {
  return Persisted(journal_->PutJob(job.Record(prior_version_)));
}

// ---------------------------------------------------------------------------------------------
// Tasks and dispatch

void Scheduler::EnqueueUnits(Job& job, const std::vector<int>& units, bool flush) {
  for (int unit : units) job.units[unit].state = UnitState::kOpen;
  QueueShards(job, tasks_.AddUnits(job.id, units, job.shard_size, flush));
}

void Scheduler::FlushOpenShard(Job& job, bool all) {
  QueueShards(job, tasks_.FlushOpenShard(job.id, job.shard_size, all));
}

void Scheduler::QueueShards(Job& job, const std::vector<uint64_t>& ids) {
  for (uint64_t id : ids) {
    for (int u : tasks_.Find(id)->units) job.units[u].state = UnitState::kQueued;
    AdoptShardTask(job, id);
  }
}

void Scheduler::AdoptShardTask(Job& job, uint64_t id) {
  Task& task = *tasks_.Find(id);
  int attempts = 0;
  for (int u : task.units) attempts = std::max(attempts, job.units[u].attempts);
  task.attempt = attempts + 1;
  job.tasks.insert(id);
}

void Scheduler::NewHyperTask(const std::string& entry_key, int attempt) {
  Task& task = tasks_.Add(TaskKind::kHyper, "", {}, /*front=*/true);
  task.hyper_key = entry_key;
  task.attempt = attempt;
}

bool Scheduler::FillTask(Task& task, v1::Task* out, std::vector<int>* overflow) {
  out->set_task_id(task.id);
  out->set_attempt(task.attempt);
  switch (task.kind) {
    case TaskKind::kNoop:
      out->mutable_noop();
      return true;
    case TaskKind::kHyper: {
      const HyperTask* generation = hyper_.Find(task.hyper_key);
      if (generation == nullptr) return false;
      auto* hyper = out->mutable_hyper();
      codec::HyperKeyToProto(generation->key, hyper->mutable_key());
      hyper->set_prior_version(prior_version_);
      hyper->set_seed(layout::HyperSeed(generation->key, prior_version_));
      return true;
    }
    case TaskKind::kShard: {
      Job* job = jobs_.Find(task.job_id);
      if (!job) return false;
      // The rooms come from the room window or the journal now, and stay with the task until its
      // result.
      std::vector<int> units;
      task.rooms.clear();
      std::shared_ptr<const EncodedRoom> last;  // the layouts of one room are adjacent units
      int last_index = -1;
      for (int unit : task.units) {
        const int room_index = RefOf(unit, job->layouts).room_index;
        if (room_index != last_index) {
          absl::StatusOr<std::shared_ptr<const EncodedRoom>> room =
              LoadRoom(*job, room_index, /*take=*/true);
          if (!room.ok()) {
            last_index = -1;
            RoomUnreadable(*job, unit, room.status());
            continue;
          }
          last = *std::move(room);
          last_index = room_index;
        }
        units.push_back(unit);
        task.rooms.push_back(last);
      }
      task.units = std::move(units);
      if (task.units.empty()) return false;
      size_t bytes = 0, keep = 0;
      for (; keep < task.units.size(); ++keep) {
        bytes += task.rooms[keep]->entry.room().size();
        if (keep > 0 && bytes > kMaxTaskBytes) break;
      }
      if (keep < task.units.size()) {
        overflow->assign(task.units.begin() + static_cast<ptrdiff_t>(keep), task.units.end());
        task.units.resize(keep);
        task.rooms.resize(keep);
      }
      auto* shard = out->mutable_shard();
      shard->set_job_id(job->id);
      *shard->mutable_layout() = job->options.layout();
      shard->set_rooms_validated(true);  // AddRoom dispatches only rooms that passed validation
      for (size_t i = 0; i < task.units.size(); ++i) {
        UnitRef ref = RefOf(task.units[i], job->layouts);
        const EncodedRoom& room = *task.rooms[i];
        auto* u = shard->add_units();
        u->set_unit(task.units[i]);
        const int layout_index = job->first_layout + ref.layout_index;
        u->set_layout_index(layout_index);
        u->set_seed(base::SeedFor(job->options.seed(), room.id, layout_index));
        u->set_room(room.entry.room());
      }
      return true;
    }
  }
  return false;
}

void Scheduler::Dispatch() {
  if (tasks_.ready_empty() || workers_.empty()) return;
  std::map<WorkerId, v1::CoordinatorMessage> batches;  // ordered: deterministic send order
  std::map<WorkerId, size_t> batch_bytes;
  const absl::Time now = clock_->Now();
  while (!tasks_.ready_empty()) {
    Worker* chosen = workers_.NextWithCredit();
    if (!chosen) break;
    Task* ready = tasks_.PopReady();
    if (ready == nullptr) continue;  // stale entry
    const uint64_t id = ready->id;
    // A job's last shards are halved as they go out, while fewer tasks are ready than there are
    // workers: the last rooms spread over every worker instead of queueing behind one of them.
    Job* owner = ready->kind == TaskKind::kShard ? jobs_.Find(ready->job_id) : nullptr;
    if (const uint64_t rest =
            tasks_.SplitAtJobEnd(id, owner != nullptr && owner->sealed, workers_.order().size());
        rest != 0) {
      AdoptShardTask(*owner, rest);
    }
    Task& task = *tasks_.Find(id);  // SplitAtJobEnd may add a task
    v1::CoordinatorMessage& batch = batches[chosen->id];
    v1::Task* out = batch.add_tasks();
    std::vector<int> overflow;
    if (!FillTask(task, out, &overflow)) {
      batch.mutable_tasks()->RemoveLast();
      const std::string job_id = task.job_id;
      RemoveTask(id);
      // Its units may all have failed on rooms the journal could not give back.
      if (Job* job = jobs_.Find(job_id)) MaybeFinishJob(*job);
      continue;
    }
    task.worker = chosen->id;
    workers_.Lease(*chosen, id, now);
    ++tasks_dispatched_;
    // A message goes out before it would pass its bound; the task starts the next one.
    const size_t task_bytes = out->ByteSizeLong();
    size_t& bytes = batch_bytes[chosen->id];
    if (bytes > 0 && bytes + task_bytes > kMaxWorkerMessageBytes) {
      v1::Task last = std::move(*batch.mutable_tasks(batch.tasks_size() - 1));
      batch.mutable_tasks()->RemoveLast();
      workers_.Send(chosen->id, std::move(batch));
      batch.Clear();
      *batch.add_tasks() = std::move(last);
      bytes = 0;
    }
    bytes += task_bytes;
    if (!overflow.empty()) {  // after the last use of `task`: Add may move it
      const std::string job_id = task.job_id;
      const uint64_t more =
          tasks_.Add(TaskKind::kShard, job_id, std::move(overflow), /*front=*/true).id;
      if (Job* job = jobs_.Find(job_id)) AdoptShardTask(*job, more);
    }
  }
  for (auto& [worker_id, message] : batches) {
    if (message.tasks_size() == 0) continue;
    workers_.Send(worker_id, std::move(message));
  }
}

void Scheduler::RemoveTask(uint64_t task_id) {
  const Task* task = tasks_.Find(task_id);
  if (task == nullptr) return;
  if (task->worker != 0) workers_.EndLease(task->worker, task_id);
  if (Job* job = jobs_.Find(task->job_id)) job->tasks.erase(task_id);
  tasks_.Erase(task_id);
}

void Scheduler::FailAssignment(uint64_t task_id, const char* why) {
  const Task* found = tasks_.Find(task_id);
  if (found == nullptr) return;
  Task task = *found;
  RemoveTask(task_id);
  ++reassignments_;
  switch (task.kind) {
    case TaskKind::kNoop:
      tasks_.Add(TaskKind::kNoop, "", {}, /*front=*/true);
      return;
    case TaskKind::kHyper: {
      HyperTask* hyper = hyper_.Find(task.hyper_key);
      if (hyper == nullptr || hyper->state != HyperState::kPending) return;
      // The jobs waiting for this key count the re-assignment as theirs.
      for (const auto& job_id : hyper->WaitingJobs()) {
        if (Job* job = jobs_.Find(job_id)) {
          ++job->reassignments;
          job->live_dirty = true;
        }
      }
      if (hyper->AssignmentFailed(options_.max_attempts, why)) {
        EndHyper(*hyper, task.hyper_key);
        return;
      }
      NewHyperTask(task.hyper_key, hyper->attempts + 1);
      return;
    }
    case TaskKind::kShard: {
      Job* job = jobs_.Find(task.job_id);
      if (!job) return;
      ++job->reassignments;
      RetryUnits(*job, task, task.units, why);
      MaybeFinishJob(*job);
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Workers

bool Scheduler::IsRetriable(const absl::Status& status) {
  return absl::IsUnavailable(status) || absl::IsResourceExhausted(status) ||
         absl::IsCancelled(status) || absl::IsAborted(status);
}

void Scheduler::RetryUnits(Job& job, const Task& task, const std::vector<int>& units,
                           absl::string_view why) {
  job.live_dirty = true;
  std::vector<int> retry;
  for (int unit : units) {
    JobUnit& u = job.units[unit];
    if (u.state == UnitState::kDone) continue;
    ++u.attempts;
    if (!job.ephemeral) (void)Persisted(journal_->PutAttempts(job.id, unit, u.attempts));
    if (u.attempts >= job.max_attempts) {
      const size_t at = std::find(task.units.begin(), task.units.end(), unit) - task.units.begin();
      const EncodedRoom& room = *task.rooms[at];
      FinishUnit(job, unit, room, nullptr,
                 absl::UnavailableError(absl::StrCat("room '", room.id, "': gave up after ",
                                                     u.attempts, " attempts (", why, ")")));
    } else {
      retry.push_back(unit);
    }
  }
  if (!retry.empty()) EnqueueUnits(job, retry, /*flush=*/true);
}

void Scheduler::WorkerConnected(WorkerId id, const v1::WorkerHello& hello, int credits,
                                std::shared_ptr<WorkerLink> link) {
  Worker& w = workers_.Connect(id, hello.worker_id(), hello.slots() + hello.prefetch(), credits,
                               std::move(link));
  v1::CoordinatorMessage welcome;
  welcome.mutable_welcome()->set_worker_id(hello.worker_id());
  welcome.mutable_welcome()->set_store_address(options_.store_address);
  welcome.mutable_welcome()->set_prior_version(prior_version_);
  welcome.mutable_welcome()->set_heartbeat_interval_ms(
      absl::ToInt64Milliseconds(options_.heartbeat_interval));
  w.link->Send(std::move(welcome));
  Dispatch();
}

void Scheduler::WorkerCredits(WorkerId id, int credits) {
  if (!workers_.AddCredits(id, credits)) return;
  Dispatch();
}

void Scheduler::WorkerHeartbeat(WorkerId id, const v1::Heartbeat& heartbeat) {
  workers_.Heartbeat(id, heartbeat);
}

void Scheduler::WorkerDisconnected(WorkerId id) {
  std::vector<uint64_t> held;
  if (!workers_.Disconnect(id, &held)) return;
  for (uint64_t task_id : held) FailAssignment(task_id, "worker lost");
  Dispatch();
}

void Scheduler::WorkerResult(WorkerId id, v1::TaskResult result) {
  workers_.Seen(id);
  const Task* found = tasks_.Find(result.task_id());
  // Unknown: the task's lease expired and it was re-queued under a new id (or its job went).
  if (found == nullptr || found->worker != id) return;
  Task task = *found;
  RemoveTask(task.id);
  bool disconnect = false;
  switch (task.kind) {
    case TaskKind::kNoop:
      ++noop_completed_;
      break;
    case TaskKind::kHyper:
      HandleHyperResult(task, result);
      break;
    case TaskKind::kShard:
      HandleShardResult(id, task, result, &disconnect);
      break;
  }
  if (disconnect) {
    const Worker& w = *workers_.Find(id);
    spdlog::error("coordinator: worker {}: {} results rejected; disconnected", w.name, w.rejected);
    w.link->Close();
    WorkerDisconnected(id);
  }
  Dispatch();
}

void Scheduler::HandleShardResult(WorkerId id, const Task& task, v1::TaskResult& result,
                                  bool* disconnect) {
  Job* job = jobs_.Find(task.job_id);
  if (!job) return;
  {
    ResultBatch batch(this, *job);  // the shard's results: one journal write, one publication
    HandleShardOutcomes(id, job, task, result, disconnect);
  }
  FlushOpenShard(*job, /*all=*/true);
  MaybeFinishJob(*job);
}

void Scheduler::HandleShardOutcomes(WorkerId id, Job* job, const Task& task, v1::TaskResult& result,
                                    bool* disconnect) {
  absl::flat_hash_map<int, size_t> in_task;  // unit -> its index in the task
  for (size_t i = 0; i < task.units.size(); ++i) in_task[task.units[i]] = i;
  absl::flat_hash_set<int> answered;
  std::vector<int> rejected;
  for (auto& outcome : *result.mutable_units()) {
    auto at = in_task.find(outcome.unit());
    if (at == in_task.end() || !answered.insert(outcome.unit()).second) continue;
    const EncodedRoom& room = *task.rooms[at->second];
    if (outcome.has_layout() || outcome.missing_hyper_size() > 0) {
      const absl::Status checked = outcome.missing_hyper_size() > 0
                                       ? CheckMissingHyper(room, outcome)
                                       : CheckLayout(room, outcome.layout());
      if (!checked.ok()) {
        spdlog::warn("coordinator: worker {}: {}", workers_.NameOf(id),
                     std::string(checked.message()));
        if (++job->units[outcome.unit()].rejections > kMaxRejections) {
          FinishUnit(*job, outcome.unit(), room, nullptr, checked);
        } else if (job->units[outcome.unit()].state == UnitState::kQueued) {
          rejected.push_back(outcome.unit());
        }
        continue;
      }
    }
    HandleUnitOutcome(*job, room, outcome);
  }
  // Rejected results are the worker's fault, not the room's: the units go back to the queue
  // uncharged, and a worker that keeps sending them is disconnected.
  if (!rejected.empty()) {
    EnqueueUnits(*job, rejected, /*flush=*/true);
    if (workers_.Rejected(id, static_cast<int>(rejected.size()))) *disconnect = true;
  }
  // Units the worker did not answer (it stopped early): back to the queue.
  std::vector<int> missing;
  for (int unit : task.units) {
    if (!answered.contains(unit) && job->units[unit].state == UnitState::kQueued) {
      missing.push_back(unit);
    }
  }
  if (!missing.empty()) {
    const absl::Status error = codec::ErrorInfoToStatus(result.error());
    if (!result.has_error() || result.infrastructure()) {
      // Stopped early, or on an infrastructure error (the store unreachable): not the rooms'
      // fault, so no attempt is charged to them.
      if (result.infrastructure()) {
        ++infrastructure_retries_;
        spdlog::warn(
            "coordinator: worker {}: task {} stopped on an infrastructure error ({}); "
            "{} rooms re-queued",
            workers_.NameOf(id), task.id, std::string(error.message()), missing.size());
      }
      EnqueueUnits(*job, missing, /*flush=*/true);
    } else if (IsRetriable(error)) {
      RetryUnits(*job, task, missing, std::string(error.message()));
    } else {
      for (int unit : missing) {
        FinishUnit(*job, unit, *task.rooms[in_task[unit]], nullptr, error);
      }
    }
  }
}

void Scheduler::HandleUnitOutcome(Job& job, const EncodedRoom& room, v1::UnitOutcome& outcome) {
  const int unit = outcome.unit();
  JobUnit& u = job.units[unit];
  if (u.state == UnitState::kDone) return;  // dedupe by (room, layout index)
  if (outcome.has_layout() && outcome.missing_hyper_size() == 0) {
    FinishUnit(job, unit, room, outcome.mutable_layout(), absl::OkStatus());
    return;
  }
  if (outcome.has_error()) {
    FinishUnit(job, unit, room, nullptr, codec::ErrorInfoToStatus(outcome.error()));
    return;
  }
  if (outcome.missing_hyper_size() == 0) {
    FinishUnit(
        job, unit, room, nullptr,
        absl::InternalError(absl::StrCat("room '", room.id, "': worker returned no layout")));
    return;
  }
  // The room waits for a generation task of every key it misses (one per key cluster-wide).
  if (++u.hyper_waits > job.max_attempts) {
    FinishUnit(job, unit, room, nullptr,
               absl::UnavailableError(
                   absl::StrCat("room '", room.id, "': hyper-relation '",
                                codec::HyperKeyFromProto(outcome.missing_hyper(0)).Encode(),
                                "' still missing after ", job.max_attempts, " generations")));
    return;
  }
  if (u.hyper_waits == 1 && RefOf(unit, job.layouts).layout_index == 0) ++job.rooms_waited;
  u.state = UnitState::kWaitingHyper;
  u.pending_keys = 0;
  for (const auto& key_proto : outcome.missing_hyper()) {
    const priors::HyperKey key = codec::HyperKeyFromProto(key_proto);
    bool created = false;
    HyperTask& hyper = hyper_.Need(key, prior_version_, &created);
    if (created) {
      NewHyperTask(HyperTaskRegistry::EntryKey(prior_version_, key.Encode()), /*attempt=*/1);
      ++hyper_tasks_created_;
      ++job.hyper_generated;
    }
    switch (hyper.state) {
      case HyperState::kPending:
        hyper.Wait(job.id, unit);
        ++u.pending_keys;
        break;
      case HyperState::kFailed:
        FinishUnit(job, unit, room, nullptr, hyper.error);
        return;
      case HyperState::kDone:
        break;  // generated meanwhile: the retry below will find it
    }
  }
  if (u.pending_keys == 0) EnqueueUnits(job, {unit}, /*flush=*/false);
}

void Scheduler::HandleHyperResult(const Task& task, const v1::TaskResult& result) {
  HyperTask* hyper = hyper_.Find(task.hyper_key);
  if (hyper == nullptr || hyper->state != HyperState::kPending) return;
  if (result.infrastructure()) {
    // The store was unreachable: generate again, charged to nobody.
    ++infrastructure_retries_;
    NewHyperTask(task.hyper_key, hyper->attempts + 1);
    return;
  }
  if (result.has_error()) {
    hyper->End(/*ok=*/false, codec::ErrorInfoToStatus(result.error()));
  } else {
    hyper->End(/*ok=*/true, absl::OkStatus());
  }
  v1::HyperDoneRecord record;
  record.set_prior_version(prior_version_);
  record.set_key(hyper->key.Encode());
  record.set_ok(hyper->state == HyperState::kDone);
  record.set_error(std::string(hyper->error.message()));
  record.set_end_sequence(++hyper_ended_);
  (void)Persisted(journal_->PutHyperDone(record));
  EndHyper(*hyper, task.hyper_key);
}

void Scheduler::EndHyper(HyperTask& hyper, const std::string& entry_key) {
  ReleaseHyperWaiters(hyper);
  DeleteHyperRecords(hyper_.Ended(entry_key));
}

void Scheduler::DeleteHyperRecords(const std::vector<HyperRecordKey>& records) {
  if (!records.empty()) (void)Persisted(journal_->DeleteHyperDone(records));
}

void Scheduler::ReleaseHyperWaiters(HyperTask& hyper) {
  std::vector<Job*> touched;
  for (const auto& [job_id, unit] : hyper.TakeWaiters()) {
    Job* job = jobs_.Find(job_id);
    if (!job || job->state != v1::JOB_RUNNING) continue;
    JobUnit& u = job->units[unit];
    if (u.state != UnitState::kWaitingHyper) continue;
    if (hyper.state == HyperState::kFailed) {
      FailUnit(*job, unit, hyper.error);
    } else if (--u.pending_keys == 0) {
      EnqueueUnits(*job, {unit}, /*flush=*/false);
    }
    if (std::find(touched.begin(), touched.end(), job) == touched.end()) touched.push_back(job);
  }
  for (Job* job : touched) {
    FlushOpenShard(*job, /*all=*/true);
    MaybeFinishJob(*job);
  }
}

// ---------------------------------------------------------------------------------------------
// Results

void Scheduler::FinishUnit(Job& job, int unit, const EncodedRoom& room, v1::RoomLayout* layout,
                           const absl::Status& error) {
  JobUnit& u = job.units[unit];
  if (u.state == UnitState::kDone) return;
  u.state = UnitState::kDone;
  UnitRef ref = RefOf(unit, job.layouts);
  v1::JobEvent event;
  v1::RoomResult* result = event.mutable_room();
  result->set_room_id(room.id);
  result->set_layout_index(job.first_layout + ref.layout_index);
  result->set_file(room.entry.file());
  result->set_room_index(ref.room_index);
  result->set_attempts(u.attempts + 1);
  absl::Status status = error;
  if (status.ok() && layout) {
    result->mutable_layout()->Swap(layout);
    const bool want_sk = job.ephemeral || job.options.include_sk_json();
    const std::string& sk_json = room.entry.sk_json();
    if (want_sk && render_sk_ && !sk_json.empty()) {
      absl::StatusOr<std::string> sk = render_sk_(sk_json, result->layout());
      if (sk.ok()) {
        result->set_sk_json(*std::move(sk));
      } else {
        status = sk.status();
        result->clear_layout();
      }
    }
  }
  if (!status.ok()) {
    // Journalled and sent once per layout of the room: whatever a client or a worker put in it
    // (an id, a field), it stays small.
    if (status.message().size() > kMaxResultErrorBytes) {
      status = absl::Status(status.code(), ClipForMessage(status.message(), kMaxResultErrorBytes));
    }
    codec::StatusToErrorInfo(status, result->mutable_error());
  }
  PendingResult pending;
  pending.unit = unit;
  pending.ok = status.ok();
  pending.record = RecordOf(*result, room.objects);
  pending.event = std::move(event);
  if (result_batch_ != nullptr && &result_batch_->job_ == &job) {
    result_batch_->results_.push_back(std::move(pending));
    return;
  }
  std::vector<PendingResult> one;
  one.push_back(std::move(pending));
  PublishResults(job, std::move(one));
}

Scheduler::ResultBatch::ResultBatch(Scheduler* scheduler, Job& job)
    : scheduler_(scheduler), job_(job), outer_(scheduler->result_batch_) {
  scheduler_->result_batch_ = this;
}

Scheduler::ResultBatch::~ResultBatch() {
  scheduler_->result_batch_ = outer_;
  scheduler_->PublishResults(job_, std::move(results_));
}

void Scheduler::PublishResults(Job& job, std::vector<PendingResult> results) {
  if (results.empty()) return;
  if (!job.ephemeral) {
    // Journal first, then publish: a client never sees a sequence number the journal lacks. A
    // result the journal cannot take is dropped, and its unit runs again once it can.
    std::vector<const v1::JobEvent*> events;
    events.reserve(results.size());
    uint64_t sequence = job.log->last_sequence();
    for (PendingResult& r : results) {
      r.event.set_sequence(++sequence);
      events.push_back(&r.event);
    }
    if (journal_failed() || !Persisted(journal_->PutEvents(job.id, events))) {
      for (const PendingResult& r : results) {
        job.units[r.unit].state = UnitState::kParked;
        parked_.emplace_back(job.id, r.unit);
      }
      return;
    }
  }
  for (const PendingResult& r : results) {
    if (r.ok) {
      ++job.done;
    } else {
      ++job.failed;
    }
    job.stats.Add(r.record);
  }
  job.live_dirty = true;
  if (job.ephemeral) {
    if (job.on_result) {
      for (const PendingResult& r : results) job.on_result(r.event.room());
    }
    return;
  }
  std::vector<v1::JobEvent> events;
  events.reserve(results.size());
  for (PendingResult& r : results) events.push_back(std::move(r.event));
  job.log->AppendAll(std::move(events));
}

void Scheduler::MaybeFinishJob(Job& job) {
  if (!job.sealed || job.state != v1::JOB_RUNNING) return;
  if (job.done + job.failed < static_cast<int64_t>(job.units.size())) return;
  job.state = v1::JOB_DONE;
  if (job.ephemeral) {
    tasks_.DropOpenShard(job.id);
    jobs_.Erase(job.id);
    return;
  }
  v1::JobEvent event;
  auto* summary = event.mutable_summary();
  summary->set_state(v1::JOB_DONE);
  *summary->mutable_progress() = job.Progress();
  *summary->mutable_stats() = job.stats.Snapshot();
  summary->set_hyper_generated(job.hyper_generated);
  summary->set_rooms_waited_for_hyper(job.rooms_waited);
  summary->set_wall_seconds(absl::ToDoubleSeconds(clock_->Now() - job.started));
  event.set_sequence(job.log->last_sequence() + 1);
  if (journal_failed() || !Persisted(journal_->PutEvent(job.id, event))) {
    job.state = v1::JOB_RUNNING;  // finished again once the journal takes the summary
    unfinished_summaries_.push_back(job.id);
    return;
  }
  job.log->SetLive(summary->progress(), summary->stats());
  MarkFinished(job);
  job.log->Append(std::move(event));
  // With its final status: recovery reads nothing else of a finished job, and clients read its
  // status there.
  const bool recorded = JournalJob(job);
  if (jobs_.ActiveJobs() == 0) {
    // Idle: the journal's memtables go to disk, so the memory the release below hands back
    // includes them, and an idle coordinator holds about the same after any job.
    if (absl::Status flushed = journal_->Flush(); !flushed.ok()) {
      spdlog::warn("coordinator: journal flush when idle: {}", std::string(flushed.message()));
    }
  }
  ReleaseFinishedJob(job, recorded ? FinalRecord::kWritten : FinalRecord::kUnwritten);
}

void Scheduler::MarkFinished(Job& job) const {
  job.finished_unix_ms = absl::ToUnixMillis(clock_->Now());
}

void Scheduler::ExpireFinishedJobs(absl::Time now) {
  if (journal_failed()) return;
  const std::vector<std::string> expired = jobs_.DueForExpiry(now, options_.retain);
  if (expired.empty()) return;
  absl::flat_hash_set<std::string> gone;
  for (const std::string& id : expired) {
    if (!Persisted(journal_->DeleteJob(id))) break;  // tried again once the journal is back
    gone.insert(id);
  }
  jobs_.Forget(gone);
  spdlog::info("coordinator: {} finished job(s) older than {} deleted (retention)", gone.size(),
               absl::FormatDuration(options_.retain));
}

bool Scheduler::Persisted(const absl::Status& write) {
  if (write.ok()) return true;
  if (journal_status_.ok()) {
    journal_status_ = write;
    journal_failed_.store(true, std::memory_order_release);
    spdlog::error(
        "coordinator journal: {}; no new work is taken and no unpersisted result is published "
        "until a write succeeds again (retried every tick)",
        write.ToString());
  }
  return false;
}

absl::Status Scheduler::JournalUnavailable() const {
  return absl::UnavailableError(
      absl::StrCat("the coordinator cannot write its journal (", journal_status_.message(),
                   "); retry when it can (health: NOT_SERVING meanwhile)"));
}

void Scheduler::RetryJournal() {
  if (!journal_failed()) return;
  if (!journal_->Resume().ok()) return;
  // Every job record again (states and room counts written while it failed), then the probe
  // has passed.
  for (const Job* job : jobs_.Unfinished()) {
    if (job->ephemeral) continue;
    if (!journal_->PutJob(job->Record(prior_version_)).ok()) return;
  }
  for (const auto& [id, held] : jobs_.Unwritten()) {
    if (!journal_->PutJob(*held->unwritten).ok()) return;
    jobs_.DropHeld(id);  // clients read its status from the journal again
  }
  spdlog::info("coordinator journal: writable again ({} results to redo)", parked_.size());
  journal_status_ = absl::OkStatus();
  journal_failed_.store(false, std::memory_order_release);
  std::vector<std::pair<std::string, int>> parked;
  parked.swap(parked_);
  // By job id: the units are queued again in the same order in every run.
  std::map<std::string, std::vector<int>> by_job;
  for (auto& [job_id, unit] : parked) by_job[job_id].push_back(unit);
  for (auto& [job_id, units] : by_job) {
    Job* job = jobs_.Find(job_id);
    if (!job || job->state != v1::JOB_RUNNING) continue;
    std::sort(units.begin(), units.end());
    EnqueueUnits(*job, units, /*flush=*/true);
  }
  std::vector<std::string> summaries;
  summaries.swap(unfinished_summaries_);
  for (const std::string& id : summaries) {
    if (Job* job = jobs_.Find(id)) MaybeFinishJob(*job);
  }
  Dispatch();
}

// ---------------------------------------------------------------------------------------------
// Time

void Scheduler::Tick() {
  RetryJournal();
  const absl::Time now = clock_->Now();
  for (WorkerId id : workers_.Silent(now)) {
    const Worker* w = workers_.Find(id);
    if (w == nullptr) continue;
    spdlog::warn("coordinator: worker {} missed its heartbeats; re-assigning its tasks", w->name);
    w->link->Close();
    WorkerDisconnected(id);
  }
  const std::vector<uint64_t> expired = workers_.ExpiredLeases(now);
  ExpireFinishedJobs(now);
  for (uint64_t id : expired) {
    // Gone meanwhile: a lease expiring before it ended its job (which took its tasks with it).
    const Task* task = tasks_.Find(id);
    if (task == nullptr) continue;
    v1::CoordinatorMessage message;
    message.add_cancels()->set_task_id(id);
    workers_.Send(task->worker, std::move(message));
    FailAssignment(id, "lease expired");
  }
  Dispatch();
}

void Scheduler::PublishLive() {
  for (Job* job : jobs_.Unfinished()) {
    if (job->ephemeral || !job->live_dirty || job->state != v1::JOB_RUNNING) continue;
    job->live_dirty = false;
    job->log->SetLive(job->Progress(), job->stats.Snapshot());
  }
}

void Scheduler::AddNoopTasks(int count) {
  for (int i = 0; i < count; ++i) tasks_.Add(TaskKind::kNoop, "", {}, /*front=*/false);
  Dispatch();
}

// ---------------------------------------------------------------------------------------------
// Recovery

namespace {

bool IsFinished(v1::JobState state) {
  return state == v1::JOB_DONE || state == v1::JOB_FAILED || state == v1::JOB_CANCELLED;
}

bool LayoutsInRange(const v1::JobOptions& o) {
  return o.layouts_per_room() >= 0 && o.layouts_per_room() <= kMaxLayoutsPerRoom;
}

bool AttemptsAndShardInRange(const v1::JobOptions& o) {
  return o.max_attempts() >= 0 && o.max_attempts() <= kMaxAttempts && o.shard_size() >= 0 &&
         o.shard_size() <= kMaxShardSize;
}

// Why a journalled job's options are ones CreateJob would refuse (empty: they are not).
std::string RecordedOptionsError(const v1::JobRecord& record) {
  const v1::JobOptions& options = record.options();
  if (!LayoutsInRange(options)) {
    return absl::StrCat("journal: job '", record.job_id(),
                        "': options.layouts_per_room out of range: ", options.layouts_per_room());
  }
  if (!AttemptsAndShardInRange(options)) {
    return absl::StrCat("journal: job '", record.job_id(),
                        "': options.max_attempts or shard_size out of range");
  }
  return "";
}

}  // namespace

absl::Status Scheduler::Recover() {
  // Every job's record, damage mark and the generated hyper-relation keys: what recovery reads
  // whatever the history. A finished job's record carries its final status; only unfinished
  // jobs (and finished ones from before final statuses were kept) have their entries read.
  // The records of jobs to read further, and what a job that finished with its final status in
  // its record keeps (its status stays in the journal): a long history costs its ids, not its
  // records, at restart too.
  std::map<std::string, v1::JobRecord> records;
  struct FinishedRecord {
    int64_t created_unix_ms;
    std::string id;
    std::string owner;
    v1::JobState state;
    int64_t finished_unix_ms;
  };
  std::vector<FinishedRecord> finished_records;
  std::vector<v1::HyperDoneRecord> hyper;
  // A corrupt entry fails its job alone (DATA_LOSS in its status); the other jobs recover.
  std::map<std::string, std::string> corrupt;  // job id -> why
  Journal::Visitor visitor;
  // (Damage marks, d/ keys, are read before job records, j/ keys.)
  // (A record is its key's job's: DecodeJournalEntry.)
  visitor.job = [&](const v1::JobRecord& r) {
    if (IsFinished(r.state()) && r.has_final_status() && !corrupt.contains(r.job_id()) &&
        RecordedOptionsError(r).empty()) {
      // A record from before finish times were kept: its retention starts now.
      finished_records.push_back(
          {r.created_unix_ms(), r.job_id(), r.owner(), r.state(),
           r.finished_unix_ms() > 0 ? r.finished_unix_ms() : absl::ToUnixMillis(clock_->Now())});
      return;
    }
    records[r.job_id()] = r;
  };
  visitor.hyper = [&](const v1::HyperDoneRecord& r) { hyper.push_back(r); };
  visitor.corrupt = [&](const std::string& key, const absl::Status& error) {
    const std::string job = JobOfJournalKey(key);
    spdlog::error("coordinator: {}{}", error.ToString(),
                  job.empty() ? " (skipped)" : absl::StrCat(" (job '", job, "' fails)"));
    if (!job.empty() && !corrupt.contains(job)) corrupt[job] = std::string(error.message());
  };
  // A job `hyperlayout journal salvage` found damaged fails, saying why.
  visitor.damaged = [&](const std::string& job, const std::string& why) {
    spdlog::error("coordinator: journal: job '{}' is damaged ({}): it fails", job, why);
    corrupt.emplace(job, why);
  };
  if (absl::Status read = journal_->ReplayJobs(visitor); !read.ok()) return read;
  // A job whose own record is lost is still reported, as failed.
  for (const auto& [id, why] : corrupt) {
    if (records.contains(id)) continue;  // (a finished record kept is not corrupt)
    v1::JobRecord& r = records[id];
    r.set_job_id(id);
    r.set_state(v1::JOB_FAILED);
    r.set_sealed(true);
  }

  // The generations of this prior version, the last ended ones (those of other versions and
  // those past the registry's bound are deleted).
  std::stable_sort(hyper.begin(), hyper.end(), [](const auto& a, const auto& b) {
    return a.end_sequence() < b.end_sequence();
  });
  if (!hyper.empty()) hyper_ended_ = std::max(hyper_ended_, hyper.back().end_sequence());
  std::vector<HyperRecordKey> stale;
  for (const auto& r : hyper) {
    for (HyperRecordKey& k : hyper_.Restore(r, prior_version_)) stale.push_back(std::move(k));
  }
  DeleteHyperRecords(stale);

  // Jobs are listed, and resume, in creation order (ties in id order).
  struct Entry {
    int64_t created_unix_ms;
    const std::string* id;
    const v1::JobRecord* record;     // to read further
    const FinishedRecord* finished;  // or finished
  };
  std::vector<Entry> ordered;
  ordered.reserve(records.size() + finished_records.size());
  for (const auto& [id, r] : records) ordered.push_back({r.created_unix_ms(), &id, &r, nullptr});
  for (const FinishedRecord& f : finished_records) {
    ordered.push_back({f.created_unix_ms, &f.id, nullptr, &f});
  }
  std::sort(ordered.begin(), ordered.end(), [](const Entry& a, const Entry& b) {
    return a.created_unix_ms != b.created_unix_ms ? a.created_unix_ms < b.created_unix_ms
                                                  : *a.id < *b.id;
  });
  int finished_read = 0, resumed = 0;
  for (const Entry& entry : ordered) {
    if (const FinishedRecord* f = entry.finished) {
      jobs_.AddFinished(f->id, f->owner, f->state, f->finished_unix_ms);
      continue;
    }
    const v1::JobRecord* record = entry.record;
    std::unique_ptr<Job> job = JobOfRecord(*record, &corrupt);
    const std::string id = job->id;
    const bool finished = job->finished();
    Job& ref = jobs_.Add(std::move(job), /*listed=*/true);
    if (finished) ++finished_read;
    RecoverJobEntries(ref, *record, &corrupt);
    if (ref.state == v1::JOB_RUNNING) {
      ++resumed;
      ResumeJob(ref);
    } else if (ref.finished()) {
      // Finished before its final status was journalled: it is, for the next start (a damaged
      // job is not: it is read in full at every start). A record from before finish times were
      // kept: its retention starts now.
      if (ref.finished_unix_ms == 0) MarkFinished(ref);
      FinalRecord final_record = FinalRecord::kDamaged;
      if (!corrupt.contains(id)) {
        final_record = JournalJob(ref) ? FinalRecord::kWritten : FinalRecord::kUnwritten;
      }
      ReleaseFinishedJob(ref, final_record);
    }
  }
  spdlog::info("coordinator: recovered {} job(s) ({} unfinished, {} finished read in full)",
               ordered.size(), resumed, finished_read);
  return absl::OkStatus();
}

std::unique_ptr<Job> Scheduler::JobOfRecord(const v1::JobRecord& record,
                                            std::map<std::string, std::string>* corrupt) {
  auto job = std::make_unique<Job>();
  job->id = record.job_id();
  job->owner = record.owner();
  job->options = record.options();
  job->state = record.state();
  // A submission cut by the restart (never sealed) keeps the rooms that reached the journal and
  // stays open to be resumed: it is never reported DONE with part of its rooms.
  job->sealed = record.sealed() || job->state == v1::JOB_DONE || job->state == v1::JOB_CANCELLED ||
                job->state == v1::JOB_FAILED;
  job->message = record.message();
  // The journal is read as untrusted bytes: options CreateJob would refuse make it corrupt.
  if (std::string why = RecordedOptionsError(record); !why.empty()) {
    corrupt->emplace(job->id, std::move(why));
    if (!LayoutsInRange(job->options)) job->options.set_layouts_per_room(1);
    if (!AttemptsAndShardInRange(job->options)) {
      job->options.set_max_attempts(0);
      job->options.set_shard_size(0);
    }
  }
  job->layouts = std::max(1, job->options.layouts_per_room());
  job->max_attempts =
      job->options.max_attempts() > 0 ? job->options.max_attempts() : options_.max_attempts;
  job->shard_size = job->options.shard_size() > 0 ? job->options.shard_size() : options_.shard_size;
  job->hyper_generated = record.hyper_generated();
  job->rooms_waited = record.rooms_waited_for_hyper();
  job->created_unix_ms = record.created_unix_ms();
  job->finished_unix_ms = record.finished_unix_ms();
  job->started = clock_->Now();
  job->log = NewEventLog(job->id, /*ephemeral=*/false);
  return job;
}

void Scheduler::RecoverJobEntries(Job& job, const v1::JobRecord& record,
                                  std::map<std::string, std::string>* corrupt) {
  std::vector<int> indices;
  std::vector<uint64_t> sequences;
  std::map<int, int> attempts;
  bool rooms_whole = true;  // rooms 0 .. job.rooms - 1 are there and readable
  bool summary = false;
  Journal::Visitor visitor;
  visitor.room = [&](const std::string&, int index, v1::JournalRoom room) {
    indices.push_back(index);
    if (!rooms_whole || index != job.rooms) {
      rooms_whole = false;  // a gap: the job keeps the prefix
      return;
    }
    if (absl::StatusOr<EncodedRoom> decoded = DecodeRoom(job.id, index, std::move(room));
        !decoded.ok()) {
      corrupt->emplace(job.id, std::string(decoded.status().message()));
      rooms_whole = false;
      return;
    }
    ++job.rooms;
  };
  visitor.event = [&](const std::string&, const v1::JobEvent& e) {
    sequences.push_back(e.sequence());
    if (e.has_summary()) summary = true;
    if (!e.has_room()) return;
    if (job.units.empty()) job.units.resize(static_cast<size_t>(job.rooms) * job.layouts);
    const int room_index = e.room().room_index();
    // 64-bit: indices read from the journal must not overflow.
    const int64_t unit = int64_t{room_index} * job.layouts + e.room().layout_index();
    if (room_index < 0 || unit < 0 || unit >= static_cast<int64_t>(job.units.size()) ||
        job.units[unit].state == UnitState::kDone) {
      return;
    }
    job.units[unit].state = UnitState::kDone;
    if (e.room().has_error()) {
      ++job.failed;
    } else {
      ++job.done;
    }
    job.stats.Add(RecordOf(e.room(), 0));
  };
  visitor.attempts = [&](const std::string&, int unit, int n) { attempts[unit] = n; };
  visitor.corrupt = [&](const std::string& key, const absl::Status& error) {
    spdlog::error("coordinator: {} (job '{}' fails)", error.ToString(), job.id);
    corrupt->emplace(job.id, std::string(error.message()));
  };
  if (absl::Status read = journal_->ReplayJob(job.id, visitor); !read.ok()) {
    corrupt->emplace(job.id, std::string(read.message()));
  }
  job.units.resize(static_cast<size_t>(job.rooms) * job.layouts);
  for (const auto& [unit, n] : attempts) {
    if (unit >= 0 && unit < static_cast<int>(job.units.size())) job.units[unit].attempts = n;
  }
  // Entries lost below what they should hold (a record dropped from a damaged log, a damaged
  // table salvaged) fail their job too; an unsealed job keeps the prefix of rooms it has.
  if (!corrupt->contains(job.id)) {
    absl::Status whole = CheckJobEntries(job.id, &record, indices, sequences);
    if (!whole.ok()) {
      spdlog::error("coordinator: {} (job '{}' fails)", std::string(whole.message()), job.id);
      corrupt->emplace(job.id, std::string(whole.message()));
    }
  }
  job.log->ResumeAt(sequences.size(), summary);
  if (summary) {
    if (job.state == v1::JOB_RUNNING || job.state == v1::JOB_RECEIVING) job.state = v1::JOB_DONE;
    // A record from before finish times were kept: its retention starts now.
    if (job.finished_unix_ms == 0) job.finished_unix_ms = absl::ToUnixMillis(clock_->Now());
  } else if (job.state == v1::JOB_RUNNING || job.state == v1::JOB_RECEIVING) {
    job.state = v1::JOB_RUNNING;
  }
  auto bad = corrupt->find(job.id);
  if (bad == corrupt->end()) return;
  // Its entries cannot all be trusted: it fails, saying why; its events so far stay readable.
  job.state = v1::JOB_FAILED;
  job.sealed = true;
  if (job.finished_unix_ms == 0) job.finished_unix_ms = absl::ToUnixMillis(clock_->Now());
  job.message =
      absl::StrCat("DATA_LOSS: ", bad->second, "; the job is not resumed (resubmit its rooms)");
  spdlog::error("coordinator: job {}: {}", job.id, job.message);
  if (!summary) {
    v1::JobEvent event;
    auto* failed = event.mutable_summary();
    failed->set_state(v1::JOB_FAILED);
    *failed->mutable_progress() = job.Progress();
    failed->set_message(job.message);
    job.log->AppendUnjournalled(std::move(event));  // recomputed at every start
  }
}

void Scheduler::ResumeJob(Job& job) {
  std::vector<int> pending;
  for (int unit = 0; unit < static_cast<int>(job.units.size()); ++unit) {
    if (job.units[unit].state != UnitState::kDone) pending.push_back(unit);
  }
  spdlog::info("coordinator: resuming job {} ({} of {} units left)", job.id, pending.size(),
               job.units.size());
  if (!job.sealed) {
    job.message = absl::StrCat("submission cut by a coordinator restart after ", job.rooms,
                               " rooms: resume it (JobOptions.resume)");
    spdlog::warn("coordinator: job {}: {}", job.id, job.message);
  }
  JournalJob(job);
  EnqueueUnits(job, pending, /*flush=*/true);
  MaybeFinishJob(job);
}

}  // namespace hl::coordinator
