#include "coordinator/job_table.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/allocator.h"
#include "core/layout/engine.h"

namespace hl::coordinator {

namespace {

using layout::kMaxDensityLevel;
constexpr double kMaxDistanceM = layout::kMaxLayoutDistanceM;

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

}  // namespace

absl::Status CheckJobOptions(const std::string& id, const v1::JobOptions& options) {
  if (options.layouts_per_room() < 0 || options.layouts_per_room() > kMaxLayoutsPerRoom) {
    return absl::InvalidArgumentError(absl::StrCat(
        "job '", id, "': options.layouts_per_room: must be in [0, ", kMaxLayoutsPerRoom, "]"));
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
  return CheckLayoutOptions(id, options.layout());
}

v1::Progress Job::Progress() const {
  v1::Progress p;
  p.set_units_total(static_cast<int64_t>(units.size()));
  p.set_units_done(done);
  p.set_units_failed(failed);
  p.set_hyper_tasks(hyper_generated);
  p.set_reassignments(reassignments);
  return p;
}

v1::JobStatus Job::Status() const {
  v1::JobStatus s;
  s.set_job_id(id);
  s.set_owner(owner);
  s.set_state(state);
  *s.mutable_options() = options;
  *s.mutable_progress() = Progress();
  s.set_last_sequence(log->last_sequence());
  s.set_sealed(sealed);
  s.set_rooms_received(rooms);
  s.set_message(message);
  s.set_hyper_generated(hyper_generated);
  s.set_rooms_waited_for_hyper(rooms_waited);
  return s;
}

v1::JobRecord Job::Record(uint64_t prior_version) const {
  v1::JobRecord record;
  record.set_job_id(id);
  record.set_owner(owner);
  *record.mutable_options() = options;
  record.set_state(state);
  record.set_sealed(sealed);
  record.set_rooms(rooms);
  record.set_created_unix_ms(created_unix_ms);
  record.set_finished_unix_ms(finished_unix_ms);
  record.set_hyper_generated(hyper_generated);
  record.set_rooms_waited_for_hyper(rooms_waited);
  record.set_prior_version(prior_version);
  record.set_message(message);
  if (finished_unix_ms > 0) *record.mutable_final_status() = Status();
  return record;
}

absl::StatusOr<std::string> JobTable::NewId(const std::string& requested, bool ephemeral) {
  auto used = [this](const std::string& id) {
    return jobs_.contains(id) || finished_.contains(id);
  };
  std::string id = requested;
  if (id.empty()) {
    do {
      id = absl::StrFormat("%s-%d", ephemeral ? "unary" : "job", next_number_++);
    } while (used(id));
    return id;
  }
  if (used(id)) return absl::AlreadyExistsError(absl::StrCat("job '", id, "' already exists"));
  if (absl::Status valid = CheckJobId(id); !valid.ok()) return valid;
  return id;
}

Job& JobTable::Add(std::unique_ptr<Job> job, bool listed) {
  Job& added = *job;
  if (listed) job->listing = List(job->id, job->owner);
  jobs_[job->id] = std::move(job);
  return added;
}

uint64_t JobTable::List(const std::string& id, const std::string& owner) {
  const uint64_t place = next_place_++;
  places_.push_back(place);
  order_.push_back(id);
  if (!owner.empty()) by_owner_[owner].push_back(place);
  return place;
}

const std::string* JobTable::IdAt(uint64_t listing) const {
  auto it = std::lower_bound(places_.begin(), places_.end(), listing);
  if (it == places_.end() || *it != listing) return nullptr;
  return &order_[it - places_.begin()];
}

uint64_t JobTable::PlaceOf(const std::string& id) const {
  if (const Job* job = Find(id)) return job->listing;
  const FinishedJob* finished = FindFinished(id);
  return finished == nullptr ? 0 : finished->listing;
}

bool JobTable::Listed(uint64_t listing, const std::string& id) const {
  return listing != 0 && PlaceOf(id) == listing;
}

void JobTable::AddFinished(const std::string& id, const std::string& owner, v1::JobState state,
                           int64_t finished_unix_ms) {
  const uint64_t listing = List(id, owner);
  finish_order_.emplace_back(finished_unix_ms, id);
  finish_order_sorted_ = false;  // recovery adds them in creation order
  finished_[id] = {.owner = Intern(owner),
                   .state = state,
                   .finished_unix_ms = finished_unix_ms,
                   .listing = listing};
}

uint32_t JobTable::Intern(const std::string& owner) {
  auto [it, added] = owner_numbers_.try_emplace(owner, static_cast<uint32_t>(owners_.size()));
  if (added) owners_.push_back(owner);
  return it->second;
}

Job* JobTable::Find(const std::string& id) {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second.get();
}

const Job* JobTable::Find(const std::string& id) const {
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second.get();
}

FinishedJob* JobTable::FindFinished(const std::string& id) {
  auto it = finished_.find(id);
  return it == finished_.end() ? nullptr : &it->second;
}

const FinishedJob* JobTable::FindFinished(const std::string& id) const {
  auto it = finished_.find(id);
  return it == finished_.end() ? nullptr : &it->second;
}

void JobTable::Erase(const std::string& id) { jobs_.erase(id); }

void JobTable::Finish(const Job& job, std::unique_ptr<FinishedJob::Held> held) {
  const std::string id = job.id;
  const FinishedJob finished = {.owner = Intern(job.owner),
                                .state = job.state,
                                .finished_unix_ms = job.finished_unix_ms,
                                .listing = job.listing};
  // A client streaming its events reads on from the same log (a held log is found as held).
  if ((held == nullptr || held->log == nullptr) && job.log.use_count() > 1) SetReader(id, job.log);
  if (held != nullptr) held_[id] = std::move(held);
  jobs_.erase(id);  // `job` is gone
  finished_[id] = finished;
  finish_order_.emplace_back(finished.finished_unix_ms, id);
  // The clock may have stepped back since the last finish.
  if (finish_order_.size() > 1 &&
      finish_order_[finish_order_.size() - 2].first > finished.finished_unix_ms) {
    finish_order_sorted_ = false;
  }
  // A finished job's memory goes back to the system instead of staying in the allocator.
  base::ReleaseFreeMemory();
}

FinishedJob::Held* JobTable::HeldOf(const std::string& id) const {
  auto it = held_.find(id);
  return it == held_.end() ? nullptr : it->second.get();
}

std::shared_ptr<JobEventLog> JobTable::LogOf(const std::string& id) const {
  if (const FinishedJob::Held* held = HeldOf(id); held != nullptr && held->log != nullptr) {
    return held->log;
  }
  auto it = readers_.find(id);
  return it == readers_.end() ? nullptr : it->second.lock();
}

void JobTable::SetReader(const std::string& id, const std::shared_ptr<JobEventLog>& log) {
  readers_[id] = log;
  if (readers_.size() >= 2 * readers_pruned_at_ + 64) {
    absl::erase_if(readers_, [](const auto& entry) { return entry.second.expired(); });
    readers_pruned_at_ = readers_.size();
  }
}

bool JobTable::Unread(const std::string& id) const {
  if (const FinishedJob::Held* held = HeldOf(id); held != nullptr && held->log != nullptr) {
    return held->log.use_count() == 1;  // the table's is the only reference
  }
  auto it = readers_.find(id);
  return it == readers_.end() || it->second.expired();
}

std::vector<std::string> JobTable::Page(const std::string& owner, uint64_t start, size_t page_size,
                                        uint64_t* next) const {
  std::vector<std::string> out;
  *next = 0;
  // Adds the job at `place` (`id`) unless it left; false once the page is full.
  auto take = [&](uint64_t place, const std::string& id) {
    if (!Listed(place, id)) return true;
    if (out.size() == page_size) {
      *next = place;
      return false;
    }
    out.push_back(id);
    return true;
  };
  if (owner.empty()) {
    for (size_t i = std::lower_bound(places_.begin(), places_.end(), start) - places_.begin();
         i < places_.size() && take(places_[i], order_[i]); ++i) {
    }
    return out;
  }
  auto mine = by_owner_.find(owner);
  if (mine == by_owner_.end()) return out;
  const std::vector<uint64_t>& places = mine->second;
  for (auto place = std::lower_bound(places.begin(), places.end(), start); place != places.end();
       ++place) {
    const std::string* id = IdAt(*place);
    if (id != nullptr && !take(*place, *id)) break;
  }
  return out;
}

std::vector<Job*> JobTable::Unfinished() {
  std::vector<Job*> out;
  out.reserve(jobs_.size());
  for (auto& [id, job] : jobs_) out.push_back(job.get());
  return out;
}

std::vector<std::pair<std::string, FinishedJob::Held*>> JobTable::Unwritten() {
  std::vector<std::pair<std::string, FinishedJob::Held*>> out;
  for (auto& [id, held] : held_) {
    if (held->unwritten != nullptr) out.emplace_back(id, held.get());
  }
  return out;
}

int JobTable::ActiveJobs(const std::string& owner) const { return CountActive(&owner); }

int JobTable::ActiveJobs() const { return CountActive(nullptr); }

int JobTable::CountActive(const std::string* owner) const {
  int active = 0;
  for (const auto& [id, job] : jobs_) {
    if ((owner == nullptr || job->owner == *owner) && !job->ephemeral &&
        (job->state == v1::JOB_RECEIVING || job->state == v1::JOB_RUNNING)) {
      ++active;
    }
  }
  return active;
}

std::vector<std::string> JobTable::DueForExpiry(absl::Time now, absl::Duration retain) {
  std::vector<std::string> due;
  if (retain <= absl::ZeroDuration() || now < next_expiry_) return due;
  next_expiry_ = now + absl::Seconds(1);
  if (!finish_order_sorted_) {
    std::stable_sort(finish_order_.begin(), finish_order_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    finish_order_sorted_ = true;
  }
  const int64_t cutoff = absl::ToUnixMillis(now - retain);
  // The due entries lead the finish order; those of jobs forgotten since (an id taken again is
  // another job, finished at another time) go, so that what is left is the jobs that wait for a
  // reader and the newly due ones.
  auto due_end = std::find_if(finish_order_.begin(), finish_order_.end(),
                              [cutoff](const auto& entry) { return entry.first > cutoff; });
  auto gone = std::remove_if(finish_order_.begin(), due_end, [this](const auto& entry) {
    const FinishedJob* job = FindFinished(entry.second);
    return job == nullptr || job->finished_unix_ms != entry.first;
  });
  finish_order_.erase(gone, due_end);
  for (const auto& entry : finish_order_) {
    if (entry.first > cutoff) break;
    // A job a client is still reading (its event stream holds the log) waits for the reader.
    if (Unread(entry.second)) due.push_back(entry.second);
  }
  return due;
}

void JobTable::Forget(const absl::flat_hash_set<std::string>& ids) {
  for (const std::string& id : ids) {
    forgotten_ += finished_.erase(id);
    held_.erase(id);
    readers_.erase(id);
  }
  // The creation order drops forgotten jobs once they are half of it (Page skips them meanwhile).
  if (forgotten_ * 2 <= order_.size()) return;
  size_t kept = 0;
  for (size_t i = 0; i < order_.size(); ++i) {
    if (!Listed(places_[i], order_[i])) continue;
    places_[kept] = places_[i];
    order_[kept] = std::move(order_[i]);
    ++kept;
  }
  places_.resize(kept);
  order_.resize(kept);
  for (auto it = by_owner_.begin(); it != by_owner_.end();) {
    std::erase_if(it->second, [&](uint64_t place) { return IdAt(place) == nullptr; });
    if (it->second.empty()) {
      by_owner_.erase(it++);
    } else {
      ++it;
    }
  }
  forgotten_ = 0;
}

}  // namespace hl::coordinator
