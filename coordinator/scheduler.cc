#include "coordinator/scheduler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "codec/codec.h"
#include "core/base/random.h"
#include "core/layout/in_process.h"
#include "spdlog/spdlog.h"

// gperftools' allocator, when the process runs on it (the hyperlayout binary links it; tests need
// not): a finished job's memory goes back to the system instead of staying in its page heap.
extern "C" void MallocExtension_ReleaseFreeMemory() __attribute__((weak));

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

namespace {

// Limits on what clients and workers send.
constexpr int kMaxAttempts = 100;
constexpr int kMaxShardSize = 100000;
// Rejected results (CheckLayout) of one unit before it fails, and of one worker before it is
// disconnected.
constexpr int kMaxRejections = 5;
constexpr int kMaxWorkerRejections = 3;
constexpr int kMaxCredits = 1 << 20;
constexpr int kMaxDensityLevel = 16;  // 2^16 poses per metre of wall
constexpr double kMaxDistanceM = 100;

// The layout options a client sets: finite distances of sane size and a density level whose
// 2^level poses per metre stay countable (a large one would overflow the pose count).
absl::Status CheckLayoutOptions(const std::string& id, const v1::LayoutOptions& layout) {
  const std::pair<bool, double> distances[] = {
      {layout.has_door_clearance_m(), layout.door_clearance_m()},
      {layout.has_window_clearance_m(), layout.window_clearance_m()},
      {layout.has_wall_gap_m(), layout.wall_gap_m()},
      {layout.has_group_gap_m(), layout.group_gap_m()}};
  const char* const names[] = {"door_clearance_m", "window_clearance_m", "wall_gap_m",
                               "group_gap_m"};
  for (size_t i = 0; i < 4; ++i) {
    const auto [has, value] = distances[i];
    if (has && !(std::isfinite(value) && std::abs(value) <= kMaxDistanceM)) {
      return absl::InvalidArgumentError(absl::StrCat("job '", id, "': options.layout.", names[i],
                                                     ": ", value, " must be finite and within ",
                                                     kMaxDistanceM, " m"));
    }
  }
  if (layout.has_max_density_level() &&
      (layout.max_density_level() < 0 || layout.max_density_level() > kMaxDensityLevel)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "job '", id, "': options.layout.max_density_level: ", layout.max_density_level(),
        " must be in [0, ", kMaxDensityLevel, "]"));
  }
  return absl::OkStatus();
}

// A job id names the job's journal keys ("r/<job>/<n>"): letters, digits, '.', '_', '-' and ':'
// only, so that no id is a prefix of another's keys.
absl::Status CheckJobId(const std::string& id) {
  constexpr size_t kMaxJobIdBytes = 128;
  const bool valid = id.size() <= kMaxJobIdBytes && std::all_of(id.begin(), id.end(), [](char c) {
                       return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '.' ||
                              c == '_' || c == '-' || c == ':';
                     });
  if (valid) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("options.job_id: '", absl::CHexEscape(id.substr(0, kMaxJobIdBytes)),
                   "' must be at most ", kMaxJobIdBytes, " letters, digits, '.', '_', '-' or ':'"));
}

// The room behind a unit: room_index = unit / layouts, layout_index = unit % layouts.
struct UnitRef {
  int room_index;
  int layout_index;
};
UnitRef RefOf(int unit, int layouts) { return {unit / layouts, unit % layouts}; }

}  // namespace

layout::RoomRecord RecordOf(const v1::RoomResult& result, int objects) {
  layout::RoomRecord record;
  record.file = result.file();
  record.room_id = result.room_id();
  record.layout_index = result.layout_index();
  record.ok = !result.has_error();
  record.error = result.error().message();
  record.objects = objects;
  if (record.ok) record.stats = codec::LayoutStatsFromProto(result.layout().stats());
  return record;
}

RoomShapeCheck ShapeCheckOf(const v1::Room& room) {
  RoomShapeCheck check;
  for (const v1::Object& o : room.objects()) {
    check.object_ids_digest += base::HashString(o.id());
  }
  if (room.shape_size() > 0) {
    check.min_x = check.max_x = room.shape(0).x();
    check.min_z = check.max_z = room.shape(0).z();
  }
  for (const v1::Point2& p : room.shape()) {
    check.min_x = std::min(check.min_x, p.x());
    check.max_x = std::max(check.max_x, p.x());
    check.min_z = std::min(check.min_z, p.z());
    check.max_z = std::max(check.max_z, p.z());
  }
  return check;
}

absl::Status CheckLayout(const EncodedRoom& room, const v1::RoomLayout& layout, double margin_m) {
  auto reject = [&room](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("room '", room.id, "': the worker's layout is not one of this room: ", why));
  };
  if (layout.room_id() != room.id) return reject(absl::StrCat("room_id '", layout.room_id(), "'"));
  if (layout.objects_size() != room.objects) {
    return reject(absl::StrCat(layout.objects_size(), " objects for ", room.objects));
  }
  uint64_t digest = 0;
  for (const v1::ObjectLayout& o : layout.objects()) {
    digest += base::HashString(o.object_id());
    const v1::Transform& t = o.transform();
    if (!std::isfinite(t.x()) || !std::isfinite(t.y()) || !std::isfinite(t.z()) ||
        !std::isfinite(t.theta())) {
      return reject(absl::StrCat("object '", o.object_id(), "': a coordinate is not finite"));
    }
    const v1::Box3& b = o.local_bbox();
    for (double v :
         {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()}) {
      if (!std::isfinite(v)) {
        return reject(absl::StrCat("object '", o.object_id(), "': its bbox is not finite"));
      }
    }
    if (o.placed() &&
        (t.x() < room.check.min_x - margin_m || t.x() > room.check.max_x + margin_m ||
         t.z() < room.check.min_z - margin_m || t.z() > room.check.max_z + margin_m)) {
      return reject(absl::StrCat("object '", o.object_id(), "' is placed outside the room"));
    }
  }
  if (digest != room.check.object_ids_digest) return reject("its object ids are not the room's");
  if (!std::isfinite(layout.stats().crowding())) return reject("stats.crowding is not finite");
  return absl::OkStatus();
}

EncodedRoom EncodeRoom(v1::SubmitRoom* room) {
  // Tasks carry the structured room only; the SK text stays with the job for rendering results.
  EncodedRoom encoded;
  v1::Room* structured = room->mutable_room();
  encoded.id = structured->id();
  encoded.objects = structured->objects_size();
  encoded.check = ShapeCheckOf(*structured);
  encoded.entry.set_file(room->file());
  encoded.entry.set_sk_json(std::move(*structured->mutable_sk_json()));
  structured->clear_sk_json();
  structured->SerializeToString(encoded.entry.mutable_room());
  v1::JournalRoom& e = encoded.entry;
  e.set_has_check(true);
  e.set_room_id(encoded.id);
  e.set_objects(encoded.objects);
  e.set_object_ids_digest(encoded.check.object_ids_digest);
  e.set_min_x(encoded.check.min_x);
  e.set_min_z(encoded.check.min_z);
  e.set_max_x(encoded.check.max_x);
  e.set_max_z(encoded.check.max_z);
  return encoded;
}

absl::StatusOr<EncodedRoom> DecodeRoom(const std::string& job_id, int room_index,
                                       v1::JournalRoom entry) {
  EncodedRoom room;
  if (entry.has_check()) {
    room.id = entry.room_id();
    room.objects = entry.objects();
    room.check = {entry.object_ids_digest(), entry.min_x(), entry.min_z(), entry.max_x(),
                  entry.max_z()};
  } else {
    v1::Room structured;
    if (!structured.ParseFromString(entry.room())) {
      return absl::DataLossError(absl::StrCat("journal: job '", job_id, "' room ", room_index,
                                              ": the room cannot be parsed"));
    }
    room.id = structured.id();
    room.objects = structured.objects_size();
    room.check = ShapeCheckOf(structured);
  }
  room.entry = std::move(entry);
  return room;
}

Scheduler::Scheduler(SchedulerOptions options, const Clock* clock, Journal* journal,
                     SkRenderer render_sk)
    : options_(std::move(options)),
      clock_(clock),
      journal_(journal),
      render_sk_(std::move(render_sk)) {}

// ---------------------------------------------------------------------------------------------
// Jobs

absl::StatusOr<std::string> Scheduler::CreateJob(const v1::JobOptions& options,
                                                 const std::string& owner) {
  if (journal_failed()) return JournalUnavailable();
  absl::StatusOr<std::string> id = CreateJobInternal(options, /*ephemeral=*/false);
  if (id.ok() && !owner.empty()) {
    Job& job = *jobs_[*id];
    job.owner = owner;
    JournalJob(job);
  }
  return id;
}

absl::StatusOr<std::string> Scheduler::CreateEphemeralJob(
    const v1::JobOptions& options, std::function<void(const v1::RoomResult&)> on_result) {
  absl::StatusOr<std::string> id = CreateJobInternal(options, /*ephemeral=*/true);
  if (id.ok()) jobs_[*id]->on_result = std::move(on_result);
  return id;
}

absl::StatusOr<std::string> Scheduler::CreateJobInternal(const v1::JobOptions& options,
                                                         bool ephemeral) {
  std::string id = options.job_id();
  if (id.empty()) {
    do {
      id = absl::StrFormat("%s-%d", ephemeral ? "unary" : "job", next_job_number_++);
    } while (jobs_.contains(id));
  } else if (jobs_.contains(id)) {
    return absl::AlreadyExistsError(absl::StrCat("job '", id, "' already exists"));
  } else if (absl::Status valid = CheckJobId(id); !valid.ok()) {
    return valid;
  }
  if (options.layouts_per_room() < 0 || options.layouts_per_room() > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("job '", id, "': options.layouts_per_room: must be in [0, 1000]"));
  }
  if (options.max_attempts() < 0 || options.max_attempts() > kMaxAttempts) {
    return absl::InvalidArgumentError(
        absl::StrCat("job '", id, "': options.max_attempts: ", options.max_attempts(),
                     " must be in [0, ", kMaxAttempts, "]"));
  }
  if (options.shard_size() < 0 || options.shard_size() > kMaxShardSize) {
    return absl::InvalidArgumentError(absl::StrCat("job '", id,
                                                   "': options.shard_size: ", options.shard_size(),
                                                   " must be in [0, ", kMaxShardSize, "]"));
  }
  if (absl::Status s = CheckLayoutOptions(id, options.layout()); !s.ok()) return s;
  auto job = std::make_unique<Job>();
  job->id = id;
  job->options = options;
  job->options.set_job_id(id);
  job->ephemeral = ephemeral;
  job->layouts = std::max(1, options.layouts_per_room());
  job->max_attempts = options.max_attempts() > 0 ? options.max_attempts() : options_.max_attempts;
  job->shard_size = options.shard_size() > 0 ? options.shard_size() : options_.shard_size;
  job->started = clock_->Now();
  job->created_unix_ms = absl::ToUnixMillis(absl::Now());
  job->log = NewEventLog(*job);
  job->submitting = true;
  jobs_[id] = std::move(job);
  if (!ephemeral) {
    job_order_.push_back(id);
    JournalJob(*jobs_[id]);
  }
  return id;
}

Scheduler::Job* Scheduler::FindJob(const std::string& id) {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second.get();
}
const Scheduler::Job* Scheduler::FindJob(const std::string& id) const {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second.get();
}

absl::Status Scheduler::AddRoom(const std::string& job_id, EncodedRoom room,
                                const absl::Status& validation) {
  Job* job = FindJob(job_id);
  if (!job) return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  if (job->sealed) {
    return absl::FailedPreconditionError(absl::StrCat("job '", job_id, "' takes no more rooms"));
  }
  if (job->state == v1::JOB_CANCELLED) return absl::OkStatus();
  // Unit indices (room index x layouts + layout index) are ints: a job holds at most that many.
  if (job->rooms >= std::numeric_limits<int>::max() / job->layouts) {
    return absl::ResourceExhaustedError(
        absl::StrCat("job '", job_id, "': more rooms than a job holds (",
                     std::numeric_limits<int>::max() / job->layouts, ")"));
  }
  const int room_index = job->rooms;
  if (!job->ephemeral) {
    // A room the journal lacks is not the job's: the submission stops, to be resumed from the
    // rooms the job has (JobStatus.rooms_received) once the journal is writable.
    if (journal_failed() || !Persisted(journal_->PutRoom(job_id, room_index, room.entry))) {
      if (job->submitting) {
        job->submitting = false;
        job->message = absl::StrCat("the journal could not store room ", room_index,
                                    "; resume the submission from there");
      }
      return JournalUnavailable();
    }
  }
  ++job->rooms;
  std::shared_ptr<const EncodedRoom> held = std::make_shared<const EncodedRoom>(std::move(room));
  if (job->ephemeral) job->held_rooms.push_back(held);
  std::vector<int> units;
  for (int l = 0; l < job->layouts; ++l) {
    job->units.emplace_back();
    units.push_back(room_index * job->layouts + l);
  }
  job->live_dirty = true;
  if (!validation.ok()) {
    for (int unit : units) FinishUnit(*job, unit, *held, nullptr, validation);
    return absl::OkStatus();
  }
  if (job->state == v1::JOB_RECEIVING) job->state = v1::JOB_RUNNING;
  EnqueueUnits(*job, units, /*flush=*/false);
  Dispatch();
  return absl::OkStatus();
}

absl::Status Scheduler::SealJob(const std::string& job_id) {
  Job* job = FindJob(job_id);
  if (!job) return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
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
  Job* job = FindJob(job_id);
  if (!job || job->sealed) return;
  job->submitting = false;
  job->message = why;
  if (!job->ephemeral) JournalJob(*job);
}

absl::StatusOr<int> Scheduler::ResumeSubmission(const std::string& job_id) {
  Job* job = FindJob(job_id);
  if (!job) return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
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
  job->message.clear();
  return job->rooms;
}

absl::StatusOr<v1::JobStatus> Scheduler::CancelJob(const std::string& job_id) {
  Job* job = FindJob(job_id);
  if (!job) return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  if (job->state == v1::JOB_DONE || job->state == v1::JOB_CANCELLED ||
      job->state == v1::JOB_FAILED) {
    return StatusOf(*job);
  }
  if (journal_failed() && !job->ephemeral) return JournalUnavailable();
  job->state = v1::JOB_CANCELLED;
  job->sealed = true;
  job->open_shard.clear();
  std::vector<uint64_t> live(job->tasks.begin(), job->tasks.end());
  std::sort(live.begin(), live.end());
  for (uint64_t id : live) {
    auto it = tasks_.find(id);
    if (it == tasks_.end()) continue;
    if (it->second.worker != 0) {
      auto w = workers_.find(it->second.worker);
      if (w != workers_.end()) {
        v1::CoordinatorMessage message;
        message.add_cancels()->set_task_id(id);
        w->second.link->Send(std::move(message));
      }
    }
    RemoveTask(id);
  }
  v1::JobEvent event;
  auto* summary = event.mutable_summary();
  summary->set_state(v1::JOB_CANCELLED);
  *summary->mutable_progress() = ProgressOf(*job);
  *summary->mutable_stats() = job->stats.Snapshot();
  summary->set_hyper_generated(job->hyper_generated);
  summary->set_rooms_waited_for_hyper(job->rooms_waited);
  summary->set_wall_seconds(absl::ToDoubleSeconds(clock_->Now() - job->started));
  summary->set_message("cancelled");
  event.set_sequence(job->log->last_sequence() + 1);
  MarkFinished(*job);
  if (!job->ephemeral) (void)Persisted(journal_->PutEvent(job->id, event));
  job->log->Append(std::move(event));
  v1::JobStatus status = StatusOf(*job);
  if (job->ephemeral) {
    jobs_.erase(job_id);
    return status;
  }
  JournalJob(*job);
  ReleaseFinishedJob(*job);
  return status;
}

v1::Progress Scheduler::ProgressOf(const Job& job) const {
  v1::Progress p;
  p.set_units_total(static_cast<int64_t>(job.units.size()));
  p.set_units_done(job.done);
  p.set_units_failed(job.failed);
  p.set_hyper_tasks(job.hyper_generated);
  p.set_reassignments(job.reassignments);
  return p;
}

v1::JobStatus Scheduler::StatusOf(const Job& job) const {
  if (job.released) return job.final_status;
  v1::JobStatus s;
  s.set_job_id(job.id);
  s.set_owner(job.owner);
  s.set_state(job.state);
  *s.mutable_options() = job.options;
  *s.mutable_progress() = ProgressOf(job);
  s.set_last_sequence(job.log->last_sequence());
  s.set_sealed(job.sealed);
  s.set_rooms_received(job.rooms);
  s.set_message(job.message);
  s.set_hyper_generated(job.hyper_generated);
  s.set_rooms_waited_for_hyper(job.rooms_waited);
  return s;
}

absl::StatusOr<v1::JobStatus> Scheduler::GetJob(const std::string& job_id) const {
  const Job* job = FindJob(job_id);
  if (!job || job->ephemeral)
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  return StatusOf(*job);
}

std::vector<v1::JobStatus> Scheduler::ListJobs() const {
  std::vector<v1::JobStatus> out;
  for (const auto& id : job_order_) {
    if (const Job* job = FindJob(id)) out.push_back(StatusOf(*job));
  }
  return out;
}

std::vector<v1::JobStatus> Scheduler::ListJobs(const std::string& owner, size_t start,
                                               size_t page_size, size_t* next) const {
  std::vector<v1::JobStatus> out;
  *next = 0;
  for (size_t i = start; i < job_order_.size(); ++i) {
    const Job* job = FindJob(job_order_[i]);
    if (!job || (!owner.empty() && job->owner != owner)) continue;
    if (out.size() == page_size) {
      *next = i;
      break;
    }
    out.push_back(StatusOf(*job));
  }
  return out;
}

absl::StatusOr<std::string> Scheduler::JobOwner(const std::string& job_id) const {
  const Job* job = FindJob(job_id);
  if (!job || job->ephemeral) {
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  }
  return job->owner;
}

int Scheduler::ActiveJobs(const std::string& owner) const {
  int active = 0;
  for (const auto& [id, job] : jobs_) {
    if (job->owner == owner && !job->ephemeral &&
        (job->state == v1::JOB_RECEIVING || job->state == v1::JOB_RUNNING)) {
      ++active;
    }
  }
  return active;
}

absl::StatusOr<std::shared_ptr<JobEventLog>> Scheduler::EventLog(const std::string& job_id) const {
  const Job* job = FindJob(job_id);
  if (!job) return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  return job->log;
}

v1::JobRecord Scheduler::JobRecordOf(const Job& job) const {
  v1::JobRecord record;
  record.set_job_id(job.id);
  record.set_owner(job.owner);
  *record.mutable_options() = job.options;
  record.set_state(job.state);
  record.set_sealed(job.sealed);
  record.set_rooms(job.rooms);
  record.set_created_unix_ms(job.created_unix_ms);
  record.set_finished_unix_ms(job.finished_unix_ms);
  record.set_hyper_generated(job.hyper_generated);
  record.set_rooms_waited_for_hyper(job.rooms_waited);
  record.set_prior_version(prior_version_);
  record.set_message(job.message);
  if (job.finished_unix_ms > 0) *record.mutable_final_status() = StatusOf(job);
  return record;
}

std::shared_ptr<JobEventLog> Scheduler::NewEventLog(const Job& job) const {
  if (job.ephemeral) return std::make_shared<JobEventLog>();
  return std::make_shared<JobEventLog>(
      [journal = journal_, id = job.id](uint64_t from, size_t max) {
        return journal->ReadEvents(id, from, max);
      });
}

void Scheduler::ReleaseFinishedJob(Job& job) {
  if (job.released) return;
  std::vector<uint64_t> live(job.tasks.begin(), job.tasks.end());
  std::sort(live.begin(), live.end());
  for (uint64_t id : live) {
    auto it = tasks_.find(id);
    if (it == tasks_.end()) continue;
    if (it->second.worker != 0) {
      if (auto w = workers_.find(it->second.worker); w != workers_.end()) {
        v1::CoordinatorMessage message;
        message.add_cancels()->set_task_id(id);
        w->second.link->Send(std::move(message));
      }
    }
    RemoveTask(id);
  }
  job.final_status = StatusOf(job);
  job.released = true;
  job.held_rooms = {};
  job.units = {};
  job.open_shard = {};
  job.tasks = {};
  job.stats = CrowdingStats();
  job.on_result = nullptr;
  job.log->ReleaseTail();
  if (!job.ephemeral && MallocExtension_ReleaseFreeMemory != nullptr) {
    MallocExtension_ReleaseFreeMemory();
  }
}

absl::StatusOr<std::shared_ptr<const EncodedRoom>> Scheduler::LoadRoom(const Job& job,
                                                                       int room_index) const {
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

void Scheduler::JournalJob(const Job& job) { (void)Persisted(journal_->PutJob(JobRecordOf(job))); }

// ---------------------------------------------------------------------------------------------
// Tasks and dispatch

void Scheduler::EnqueueUnits(Job& job, const std::vector<int>& units, bool flush) {
  for (int unit : units) {
    job.units[unit].state = UnitState::kOpen;
    job.open_shard.push_back(unit);
  }
  FlushOpenShard(job, flush);
}

void Scheduler::FlushOpenShard(Job& job, bool all) {
  const size_t shard = static_cast<size_t>(job.shard_size);
  size_t begin = 0;
  while (job.open_shard.size() - begin >= shard || (all && begin < job.open_shard.size())) {
    size_t end = std::min(job.open_shard.size(), begin + shard);
    std::vector<int> units(job.open_shard.begin() + begin, job.open_shard.begin() + end);
    for (int u : units) job.units[u].state = UnitState::kQueued;
    NewTask(TaskKind::kShard, job.id, std::move(units), /*front=*/false);
    begin = end;
  }
  job.open_shard.erase(job.open_shard.begin(), job.open_shard.begin() + begin);
}

uint64_t Scheduler::NewTask(TaskKind kind, const std::string& job_id, std::vector<int> units,
                            bool front) {
  Task task;
  task.id = next_task_id_++;
  task.kind = kind;
  task.job_id = job_id;
  task.units = std::move(units);
  if (kind == TaskKind::kShard) {
    Job* job = FindJob(job_id);
    int attempts = 0;
    for (int u : task.units) attempts = std::max(attempts, job->units[u].attempts);
    task.attempt = attempts + 1;
    job->tasks.insert(task.id);
  }
  const uint64_t id = task.id;
  tasks_[id] = std::move(task);
  if (front) {
    ready_.push_front(id);
  } else {
    ready_.push_back(id);
  }
  return id;
}

bool Scheduler::FillTask(Task& task, v1::Task* out) {
  out->set_task_id(task.id);
  out->set_attempt(task.attempt);
  switch (task.kind) {
    case TaskKind::kNoop:
      out->mutable_noop();
      return true;
    case TaskKind::kHyper: {
      auto it = hyper_.find(task.hyper_key);
      if (it == hyper_.end()) return false;
      auto* hyper = out->mutable_hyper();
      codec::HyperKeyToProto(it->second.key, hyper->mutable_key());
      hyper->set_prior_version(prior_version_);
      hyper->set_seed(layout::HyperSeed(it->second.key, prior_version_));
      return true;
    }
    case TaskKind::kShard: {
      Job* job = FindJob(task.job_id);
      if (!job || job->released) return false;
      // The rooms come from the journal now and stay with the task until its result.
      std::vector<int> units;
      task.rooms.clear();
      std::shared_ptr<const EncodedRoom> last;  // the layouts of one room are adjacent units
      int last_index = -1;
      for (int unit : task.units) {
        const int room_index = RefOf(unit, job->layouts).room_index;
        if (room_index != last_index) {
          absl::StatusOr<std::shared_ptr<const EncodedRoom>> room = LoadRoom(*job, room_index);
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
      auto* shard = out->mutable_shard();
      shard->set_job_id(job->id);
      *shard->mutable_layout() = job->options.layout();
      shard->set_rooms_validated(true);  // AddRoom dispatches only rooms that passed validation
      for (size_t i = 0; i < task.units.size(); ++i) {
        UnitRef ref = RefOf(task.units[i], job->layouts);
        const EncodedRoom& room = *task.rooms[i];
        auto* u = shard->add_units();
        u->set_unit(task.units[i]);
        u->set_layout_index(ref.layout_index);
        u->set_seed(base::SeedFor(job->options.seed(), room.id, ref.layout_index));
        u->set_room(room.entry.room());
      }
      return true;
    }
  }
  return false;
}

void Scheduler::Dispatch() {
  if (ready_.empty() || worker_order_.empty()) return;
  std::map<WorkerId, v1::CoordinatorMessage> batches;  // ordered: deterministic send order
  const absl::Time now = clock_->Now();
  while (!ready_.empty()) {
    // The next worker with a credit, round robin from where the last dispatch stopped.
    Worker* chosen = nullptr;
    for (size_t i = 0; i < worker_order_.size(); ++i) {
      size_t k = (next_worker_ + i) % worker_order_.size();
      Worker& w = workers_[worker_order_[k]];
      if (w.credits > 0) {
        chosen = &w;
        next_worker_ = k + 1;
        break;
      }
    }
    if (!chosen) break;
    uint64_t id = ready_.front();
    ready_.pop_front();
    auto it = tasks_.find(id);
    if (it == tasks_.end() || it->second.worker != 0) continue;  // stale entry
    SplitAtJobEnd(it->second);
    it = tasks_.find(id);  // SplitAtJobEnd may add a task
    Task& task = it->second;
    v1::Task* out = batches[chosen->id].add_tasks();
    if (!FillTask(task, out)) {
      batches[chosen->id].mutable_tasks()->RemoveLast();
      const std::string job_id = task.job_id;
      RemoveTask(id);
      // Its units may all have failed on rooms the journal could not give back.
      if (Job* job = FindJob(job_id); job && !job->released) MaybeFinishJob(*job);
      continue;
    }
    task.worker = chosen->id;
    task.lease_deadline = now + options_.lease;
    chosen->tasks.insert(id);
    --chosen->credits;
    ++tasks_dispatched_;
  }
  for (auto& [worker_id, message] : batches) {
    if (message.tasks_size() == 0) continue;
    workers_[worker_id].link->Send(std::move(message));
  }
}

void Scheduler::SplitAtJobEnd(Task& task) {
  // A job's last shards are halved as they go out, while fewer tasks are ready than there are
  // workers: the last rooms spread over every worker instead of queueing behind one of them.
  // Re-assigned units (attempt > 1) keep their shards.
  if (task.kind != TaskKind::kShard || task.units.size() < 2 || task.attempt > 1) return;
  if (ready_.size() >= worker_order_.size()) return;
  const Job* job = FindJob(task.job_id);
  if (!job || !job->sealed) return;
  std::vector<int> rest(task.units.begin() + task.units.size() / 2, task.units.end());
  task.units.resize(task.units.size() / 2);
  const std::string job_id = task.job_id;  // NewTask may move `task` (tasks_ rehashes)
  NewTask(TaskKind::kShard, job_id, std::move(rest), /*front=*/true);
}

void Scheduler::RemoveTask(uint64_t task_id) {
  auto it = tasks_.find(task_id);
  if (it == tasks_.end()) return;
  if (it->second.worker != 0) {
    auto w = workers_.find(it->second.worker);
    if (w != workers_.end()) w->second.tasks.erase(task_id);
  }
  if (Job* job = FindJob(it->second.job_id)) job->tasks.erase(task_id);
  tasks_.erase(it);
}

void Scheduler::FailAssignment(uint64_t task_id, const char* why) {
  auto it = tasks_.find(task_id);
  if (it == tasks_.end()) return;
  Task task = it->second;
  RemoveTask(task_id);
  ++reassignments_;
  switch (task.kind) {
    case TaskKind::kNoop:
      NewTask(TaskKind::kNoop, "", {}, /*front=*/true);
      return;
    case TaskKind::kHyper: {
      auto h = hyper_.find(task.hyper_key);
      if (h == hyper_.end()) return;
      HyperEntry& entry = h->second;
      // The jobs waiting for this key count the re-assignment as theirs.
      std::vector<std::string> waiting_jobs;
      for (const auto& [job_id, unit] : entry.waiters) waiting_jobs.push_back(job_id);
      std::sort(waiting_jobs.begin(), waiting_jobs.end());
      waiting_jobs.erase(std::unique(waiting_jobs.begin(), waiting_jobs.end()), waiting_jobs.end());
      for (const auto& job_id : waiting_jobs) {
        if (Job* job = FindJob(job_id)) {
          ++job->reassignments;
          job->live_dirty = true;
        }
      }
      if (++entry.attempts >= options_.max_attempts) {
        entry.state = HyperState::kFailed;
        entry.error = absl::UnavailableError(absl::StrCat("hyper-relation '", entry.key.Encode(),
                                                          "': generation gave up after ",
                                                          entry.attempts, " attempts (", why, ")"));
        ReleaseHyperWaiters(entry);
        return;
      }
      uint64_t id = NewTask(TaskKind::kHyper, "", {}, /*front=*/true);
      tasks_[id].hyper_key = task.hyper_key;
      tasks_[id].attempt = entry.attempts + 1;
      return;
    }
    case TaskKind::kShard: {
      Job* job = FindJob(task.job_id);
      if (!job || job->released) return;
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
    Unit& u = job.units[unit];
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
  Worker& w = workers_[id];
  w.id = id;
  w.name = hello.worker_id();
  w.credits = std::clamp(credits, 0, kMaxCredits);
  w.last_seen = clock_->Now();
  w.link = std::move(link);
  worker_order_.push_back(id);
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
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  // Credits come from the network: their sum is capped, never overflows.
  it->second.credits = static_cast<int>(
      std::min<int64_t>(kMaxCredits, int64_t{it->second.credits} + std::max(0, credits)));
  it->second.last_seen = clock_->Now();
  Dispatch();
}

void Scheduler::WorkerHeartbeat(WorkerId id, const v1::Heartbeat& heartbeat) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  it->second.last_seen = clock_->Now();
  if (heartbeat.has_cache()) it->second.cache = heartbeat.cache();
}

int Scheduler::TasksHeldBy(WorkerId id) const {
  auto it = workers_.find(id);
  return it == workers_.end() ? -1 : static_cast<int>(it->second.tasks.size());
}

void Scheduler::WorkerDisconnected(WorkerId id) {
  auto it = workers_.find(id);
  if (it == workers_.end()) return;
  const v1::CacheCounters& cache = it->second.cache;
  const int64_t lookups = cache.hits() + cache.misses();
  spdlog::info(
      "coordinator: worker {} left; its prior cache: {} hits, {} misses ({:.1f}% hits), {} bytes",
      it->second.name, cache.hits(), cache.misses(),
      lookups > 0 ? 100.0 * static_cast<double>(cache.hits()) / static_cast<double>(lookups) : 0.0,
      cache.bytes());
  std::vector<uint64_t> held(it->second.tasks.begin(), it->second.tasks.end());
  std::sort(held.begin(), held.end());
  workers_.erase(it);
  worker_order_.erase(std::remove(worker_order_.begin(), worker_order_.end(), id),
                      worker_order_.end());
  for (uint64_t task_id : held) FailAssignment(task_id, "worker lost");
  Dispatch();
}

void Scheduler::WorkerResult(WorkerId id, v1::TaskResult result) {
  if (auto w = workers_.find(id); w != workers_.end()) w->second.last_seen = clock_->Now();
  auto it = tasks_.find(result.task_id());
  // Unknown: the task's lease expired and it was re-queued under a new id (or its job went).
  if (it == tasks_.end() || it->second.worker != id) return;
  Task task = it->second;
  RemoveTask(task.id);
  bool disconnect = false;
  switch (task.kind) {
    case TaskKind::kNoop:
      ++noop_completed_;
      break;
    case TaskKind::kHyper:
      HandleHyperResult(task, result);
      break;
    case TaskKind::kShard: {
      Job* job = FindJob(task.job_id);
      if (!job || job->released) break;
      absl::flat_hash_map<int, size_t> in_task;  // unit -> its index in the task
      for (size_t i = 0; i < task.units.size(); ++i) in_task[task.units[i]] = i;
      absl::flat_hash_set<int> answered;
      std::vector<int> rejected;
      for (auto& outcome : *result.mutable_units()) {
        auto at = in_task.find(outcome.unit());
        if (at == in_task.end() || !answered.insert(outcome.unit()).second) continue;
        const EncodedRoom& room = *task.rooms[at->second];
        if (outcome.has_layout()) {
          if (absl::Status checked = CheckLayout(room, outcome.layout()); !checked.ok()) {
            spdlog::warn("coordinator: worker {}: {}",
                         workers_.contains(id) ? workers_[id].name : "?",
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
        if (auto w = workers_.find(id); w != workers_.end()) {
          w->second.rejected += static_cast<int>(rejected.size());
          if (w->second.rejected >= kMaxWorkerRejections) disconnect = true;
        }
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
                workers_.contains(id) ? workers_[id].name : "?", task.id,
                std::string(error.message()), missing.size());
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
      FlushOpenShard(*job, /*all=*/true);
      MaybeFinishJob(*job);
      break;
    }
  }
  if (disconnect) {
    spdlog::error("coordinator: worker {}: {} results rejected; disconnected", workers_[id].name,
                  workers_[id].rejected);
    workers_[id].link->Close();
    WorkerDisconnected(id);
  }
  Dispatch();
}

void Scheduler::HandleUnitOutcome(Job& job, const EncodedRoom& room, v1::UnitOutcome& outcome) {
  const int unit = outcome.unit();
  Unit& u = job.units[unit];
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
    priors::HyperKey key = codec::HyperKeyFromProto(key_proto);
    std::string entry_key = HyperEntryKey(key.Encode());
    auto [it, inserted] = hyper_.try_emplace(entry_key);
    HyperEntry& entry = it->second;
    if (inserted) {
      entry.key = key;
      uint64_t id = NewTask(TaskKind::kHyper, "", {}, /*front=*/true);
      tasks_[id].hyper_key = entry_key;
      ++hyper_tasks_created_;
      ++job.hyper_generated;
    }
    switch (entry.state) {
      case HyperState::kPending:
        entry.waiters.emplace_back(job.id, unit);
        ++u.pending_keys;
        break;
      case HyperState::kFailed:
        FinishUnit(job, unit, room, nullptr, entry.error);
        return;
      case HyperState::kDone:
        break;  // generated meanwhile: the retry below will find it
    }
  }
  if (u.pending_keys == 0) EnqueueUnits(job, {unit}, /*flush=*/false);
}

void Scheduler::HandleHyperResult(const Task& task, const v1::TaskResult& result) {
  auto it = hyper_.find(task.hyper_key);
  if (it == hyper_.end()) return;
  HyperEntry& entry = it->second;
  if (entry.state != HyperState::kPending) return;
  if (result.infrastructure()) {
    // The store was unreachable: generate again, charged to nobody.
    ++infrastructure_retries_;
    uint64_t id = NewTask(TaskKind::kHyper, "", {}, /*front=*/true);
    tasks_[id].hyper_key = task.hyper_key;
    tasks_[id].attempt = entry.attempts + 1;
    return;
  }
  if (result.has_error()) {
    entry.state = HyperState::kFailed;
    entry.error = codec::ErrorInfoToStatus(result.error());
  } else {
    entry.state = HyperState::kDone;
  }
  v1::HyperDoneRecord record;
  record.set_prior_version(prior_version_);
  record.set_key(entry.key.Encode());
  record.set_ok(entry.state == HyperState::kDone);
  record.set_error(std::string(entry.error.message()));
  (void)Persisted(journal_->PutHyperDone(record));
  ReleaseHyperWaiters(entry);
}

void Scheduler::ReleaseHyperWaiters(HyperEntry& entry) {
  std::vector<std::pair<std::string, int>> waiters;
  waiters.swap(entry.waiters);
  std::vector<Job*> touched;
  for (const auto& [job_id, unit] : waiters) {
    Job* job = FindJob(job_id);
    if (!job || job->state != v1::JOB_RUNNING) continue;
    Unit& u = job->units[unit];
    if (u.state != UnitState::kWaitingHyper) continue;
    if (entry.state == HyperState::kFailed) {
      FailUnit(*job, unit, entry.error);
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

std::string Scheduler::HyperEntryKey(const std::string& encoded) const {
  return absl::StrCat(prior_version_, "/", encoded);
}

// ---------------------------------------------------------------------------------------------
// Results

void Scheduler::FinishUnit(Job& job, int unit, const EncodedRoom& room, v1::RoomLayout* layout,
                           const absl::Status& error) {
  Unit& u = job.units[unit];
  if (u.state == UnitState::kDone) return;
  u.state = UnitState::kDone;
  UnitRef ref = RefOf(unit, job.layouts);
  v1::JobEvent event;
  v1::RoomResult* result = event.mutable_room();
  result->set_room_id(room.id);
  result->set_layout_index(ref.layout_index);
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
  if (!status.ok()) codec::StatusToErrorInfo(status, result->mutable_error());
  if (!job.ephemeral) {
    // Journal first, then publish: a client never sees a sequence number the journal lacks. A
    // result the journal cannot take is dropped, and its unit runs again once it can.
    event.set_sequence(job.log->last_sequence() + 1);
    if (journal_failed() || !Persisted(journal_->PutEvent(job.id, event))) {
      u.state = UnitState::kParked;
      parked_.emplace_back(job.id, unit);
      return;
    }
  }
  if (!status.ok()) {
    ++job.failed;
  } else {
    ++job.done;
  }
  job.stats.Add(RecordOf(*result, room.objects));
  job.live_dirty = true;
  if (job.ephemeral) {
    if (job.on_result) job.on_result(*result);
    return;
  }
  job.log->Append(std::move(event));
}

void Scheduler::MaybeFinishJob(Job& job) {
  if (!job.sealed || job.state != v1::JOB_RUNNING) return;
  if (job.done + job.failed < static_cast<int64_t>(job.units.size())) return;
  job.state = v1::JOB_DONE;
  if (job.ephemeral) {
    jobs_.erase(job.id);
    return;
  }
  v1::JobEvent event;
  auto* summary = event.mutable_summary();
  summary->set_state(v1::JOB_DONE);
  *summary->mutable_progress() = ProgressOf(job);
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
  JournalJob(job);  // with its final status: recovery reads nothing else of a finished job
  ReleaseFinishedJob(job);
}

void Scheduler::MarkFinished(Job& job) const {
  job.finished_unix_ms = absl::ToUnixMillis(clock_->Now());
}

void Scheduler::ExpireFinishedJobs(absl::Time now) {
  if (options_.retain <= absl::ZeroDuration() || now < next_expiry_ || journal_failed()) return;
  next_expiry_ = now + absl::Seconds(1);
  const int64_t cutoff = absl::ToUnixMillis(now - options_.retain);
  std::vector<std::string> expired;
  for (const std::string& id : job_order_) {
    const Job* job = FindJob(id);
    // A job a client is still reading (its event stream holds the log) waits for the reader.
    if (job != nullptr && job->finished_unix_ms > 0 && job->finished_unix_ms <= cutoff &&
        job->log.use_count() == 1) {
      expired.push_back(id);
    }
  }
  if (expired.empty()) return;
  absl::flat_hash_set<std::string> gone;
  for (const std::string& id : expired) {
    if (!Persisted(journal_->DeleteJob(id))) break;  // tried again once the journal is back
    jobs_.erase(id);
    gone.insert(id);
  }
  std::erase_if(job_order_, [&](const std::string& id) { return gone.contains(id); });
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
  for (const std::string& id : job_order_) {
    const Job* job = FindJob(id);
    if (!job) continue;
    if (!journal_->PutJob(JobRecordOf(*job)).ok()) return;
  }
  spdlog::info("coordinator journal: writable again ({} results to redo)", parked_.size());
  journal_status_ = absl::OkStatus();
  journal_failed_.store(false, std::memory_order_release);
  std::vector<std::pair<std::string, int>> parked;
  parked.swap(parked_);
  absl::flat_hash_map<std::string, std::vector<int>> by_job;
  for (auto& [job_id, unit] : parked) by_job[job_id].push_back(unit);
  for (auto& [job_id, units] : by_job) {
    Job* job = FindJob(job_id);
    if (!job || job->state != v1::JOB_RUNNING) continue;
    std::sort(units.begin(), units.end());
    EnqueueUnits(*job, units, /*flush=*/true);
  }
  std::vector<std::string> summaries;
  summaries.swap(unfinished_summaries_);
  for (const std::string& id : summaries) {
    if (Job* job = FindJob(id)) MaybeFinishJob(*job);
  }
  Dispatch();
}

// ---------------------------------------------------------------------------------------------
// Time

void Scheduler::Tick() {
  RetryJournal();
  const absl::Time now = clock_->Now();
  std::vector<WorkerId> silent;
  for (WorkerId id : worker_order_) {
    if (now - workers_[id].last_seen > options_.heartbeat_timeout) silent.push_back(id);
  }
  for (WorkerId id : silent) {
    spdlog::warn("coordinator: worker {} missed its heartbeats; re-assigning its tasks",
                 workers_[id].name);
    workers_[id].link->Close();
    WorkerDisconnected(id);
  }
  std::vector<uint64_t> expired;
  for (const auto& [id, task] : tasks_) {
    if (task.worker != 0 && task.lease_deadline < now) expired.push_back(id);
  }
  std::sort(expired.begin(), expired.end());
  ExpireFinishedJobs(now);
  for (uint64_t id : expired) {
    WorkerId holder = tasks_[id].worker;
    if (auto w = workers_.find(holder); w != workers_.end()) {
      v1::CoordinatorMessage message;
      message.add_cancels()->set_task_id(id);
      w->second.link->Send(std::move(message));
    }
    FailAssignment(id, "lease expired");
  }
  Dispatch();
}

void Scheduler::PublishLive() {
  for (const auto& id : job_order_) {
    Job* job = FindJob(id);
    if (!job || !job->live_dirty || job->state != v1::JOB_RUNNING) continue;
    job->live_dirty = false;
    job->log->SetLive(ProgressOf(*job), job->stats.Snapshot());
  }
}

void Scheduler::AddNoopTasks(int count) {
  for (int i = 0; i < count; ++i) NewTask(TaskKind::kNoop, "", {}, /*front=*/false);
  Dispatch();
}

// ---------------------------------------------------------------------------------------------
// Recovery

absl::Status Scheduler::Recover() {
  // Every job's record, damage mark and the generated hyper-relation keys: what recovery reads
  // whatever the history. A finished job's record carries its final status; only unfinished
  // jobs (and finished ones from before final statuses were kept) have their entries read.
  std::map<std::string, v1::JobRecord> records;
  std::vector<v1::HyperDoneRecord> hyper;
  // A corrupt entry fails its job alone (DATA_LOSS in its status); the other jobs recover.
  std::map<std::string, std::string> corrupt;  // job id -> why
  Journal::Visitor visitor;
  visitor.job = [&](const v1::JobRecord& r) { records[r.job_id()] = r; };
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
    if (records.contains(id)) continue;
    v1::JobRecord& r = records[id];
    r.set_job_id(id);
    r.set_state(v1::JOB_FAILED);
    r.set_sealed(true);
  }

  for (const auto& r : hyper) {
    if (r.prior_version() != prior_version_) continue;
    HyperEntry& entry = hyper_[HyperEntryKey(r.key())];
    size_t bar = r.key().find('|');
    std::vector<std::string> secondaries;
    if (bar != std::string::npos && bar + 1 < r.key().size()) {
      secondaries = absl::StrSplit(r.key().substr(bar + 1), ',');
    }
    entry.key = priors::HyperKey::Make(r.key().substr(0, bar), std::move(secondaries));
    entry.state = r.ok() ? HyperState::kDone : HyperState::kFailed;
    if (!r.ok()) entry.error = absl::UnavailableError(r.error());
  }

  // Jobs resume in creation order.
  std::vector<const v1::JobRecord*> ordered;
  ordered.reserve(records.size());
  for (const auto& [id, r] : records) ordered.push_back(&r);
  std::stable_sort(ordered.begin(), ordered.end(), [](const auto* a, const auto* b) {
    return a->created_unix_ms() < b->created_unix_ms();
  });
  int finished_read = 0, resumed = 0;
  for (const v1::JobRecord* record : ordered) {
    std::unique_ptr<Job> job = JobOfRecord(*record, &corrupt);
    const std::string id = job->id;
    job_order_.push_back(id);
    Job& ref = *job;
    jobs_[id] = std::move(job);
    const bool finished =
        ref.state == v1::JOB_DONE || ref.state == v1::JOB_FAILED || ref.state == v1::JOB_CANCELLED;
    if (finished && record->has_final_status() && !corrupt.contains(id)) {
      ref.rooms = record->rooms();
      ref.final_status = record->final_status();
      ref.released = true;
      ref.log->ResumeAt(ref.final_status.last_sequence(), /*closed=*/true);
      continue;
    }
    if (finished) ++finished_read;
    RecoverJobEntries(ref, *record, &corrupt);
    if (ref.state == v1::JOB_RUNNING) {
      ++resumed;
      ResumeJob(ref);
    } else if (!ref.released) {
      // Finished before its final status was journalled: it is, for the next start.
      if (!corrupt.contains(id)) JournalJob(ref);
      ReleaseFinishedJob(ref);
    }
  }
  spdlog::info("coordinator: recovered {} job(s) ({} unfinished, {} finished read in full)",
               ordered.size(), resumed, finished_read);
  return absl::OkStatus();
}

std::unique_ptr<Scheduler::Job> Scheduler::JobOfRecord(
    const v1::JobRecord& record, std::map<std::string, std::string>* corrupt) {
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
  if (job->options.layouts_per_room() < 0 || job->options.layouts_per_room() > 1000) {
    corrupt->emplace(job->id, absl::StrCat("journal: job '", job->id,
                                           "': options.layouts_per_room out of range: ",
                                           job->options.layouts_per_room()));
    job->options.set_layouts_per_room(1);
  }
  if (job->options.max_attempts() < 0 || job->options.max_attempts() > kMaxAttempts ||
      job->options.shard_size() < 0 || job->options.shard_size() > kMaxShardSize) {
    corrupt->emplace(job->id, absl::StrCat("journal: job '", job->id,
                                           "': options.max_attempts or shard_size out of range"));
    job->options.set_max_attempts(0);
    job->options.set_shard_size(0);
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
  job->log = NewEventLog(*job);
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
    *failed->mutable_progress() = ProgressOf(job);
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
