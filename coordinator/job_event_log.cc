#include "coordinator/job_event_log.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace hl::coordinator {

JobEventLog::JobEventLog(JournalReader journal, size_t tail)
    : journal_(std::move(journal)), tail_capacity_(std::max<size_t>(1, tail)) {}

uint64_t JobEventLog::Append(v1::JobEvent event) {
  hl::base::MutexLock lock(&mu_);
  return Add(std::move(event), /*journalled=*/journal_ != nullptr);
}

void JobEventLog::AppendAll(std::vector<v1::JobEvent> events) {
  hl::base::MutexLock lock(&mu_);
  for (v1::JobEvent& event : events)
    (void)Add(std::move(event), /*journalled=*/journal_ != nullptr);
}

uint64_t JobEventLog::AppendUnjournalled(v1::JobEvent event) {
  hl::base::MutexLock lock(&mu_);
  return Add(std::move(event), /*journalled=*/false);
}

uint64_t JobEventLog::Add(v1::JobEvent event, bool journalled) {
  if (closed_) return 0;
  const uint64_t sequence = ++last_sequence_;
  event.set_sequence(sequence);
  if (event.has_summary()) closed_ = true;
  if (!journalled) unjournalled_from_ = std::min(unjournalled_from_, sequence);
  tail_.push_back(std::make_shared<const v1::JobEvent>(std::move(event)));
  // Journalled events beyond the tail's capacity are read from the journal from now on.
  while (tail_.size() > tail_capacity_ && first_in_tail_ < unjournalled_from_) {
    tail_.pop_front();
    ++first_in_tail_;
  }
  return sequence;
}

void JobEventLog::ResumeAt(uint64_t last_sequence, bool closed) {
  hl::base::MutexLock lock(&mu_);
  tail_.clear();
  last_sequence_ = last_sequence;
  first_in_tail_ = last_sequence + 1;
  closed_ = closed;
}

void JobEventLog::ReleaseTail() {
  hl::base::MutexLock lock(&mu_);
  if (!journal_) return;
  while (!tail_.empty() && first_in_tail_ < unjournalled_from_) {
    tail_.pop_front();
    ++first_in_tail_;
  }
}

void JobEventLog::SetLive(const v1::Progress& progress, const v1::StatsSnapshot& stats) {
  hl::base::MutexLock lock(&mu_);
  progress_ = progress;
  stats_ = stats;
  ++live_version_;
}

absl::StatusOr<std::vector<std::shared_ptr<const v1::JobEvent>>> JobEventLog::Read(
    uint64_t from, size_t max) const {
  from = std::max<uint64_t>(from, 1);
  std::vector<std::shared_ptr<const v1::JobEvent>> out;
  uint64_t first_in_tail = 0;
  {
    hl::base::MutexLock lock(&mu_);
    first_in_tail = first_in_tail_;
    if (from >= first_in_tail || !journal_) {
      for (uint64_t s = std::max(from, first_in_tail_); s <= last_sequence_ && out.size() < max;
           ++s) {
        out.push_back(tail_[s - first_in_tail_]);
      }
      return out;
    }
  }
  // Older than the tail: from the journal (without the lock, which appends need), up to the
  // tail as it was; the caller reads on from there.
  const size_t count = static_cast<size_t>(std::min<uint64_t>(max, first_in_tail - from));
  absl::StatusOr<std::vector<v1::JobEvent>> older = journal_(from, count);
  if (!older.ok()) return older.status();
  for (size_t i = 0; i < older->size(); ++i) {
    // The journal's keys are ordered and gapless (recovery checks): a gap is damage.
    if ((*older)[i].sequence() != from + i) {
      return absl::DataLossError(absl::StrCat("journal: event ", from + i, " is lost"));
    }
    out.push_back(std::make_shared<const v1::JobEvent>(std::move((*older)[i])));
  }
  if (out.size() < count) {
    return absl::DataLossError(absl::StrCat("journal: event ", from + out.size(), " is lost"));
  }
  return out;
}

uint64_t JobEventLog::last_sequence() const {
  hl::base::MutexLock lock(&mu_);
  return last_sequence_;
}

bool JobEventLog::closed() const {
  hl::base::MutexLock lock(&mu_);
  return closed_;
}

size_t JobEventLog::events_in_memory() const {
  hl::base::MutexLock lock(&mu_);
  return tail_.size();
}

uint64_t JobEventLog::Live(v1::Progress* progress, v1::StatsSnapshot* stats) const {
  hl::base::MutexLock lock(&mu_);
  if (progress) *progress = progress_;
  if (stats) *stats = stats_;
  return live_version_;
}

void JobEventLog::Wait(uint64_t after_sequence, uint64_t after_live, absl::Duration timeout) const {
  hl::base::MutexLock lock(&mu_);
  struct Args {
    const JobEventLog* self;
    uint64_t after_sequence;
    uint64_t after_live;
  } args{this, after_sequence, after_live};
  auto changed = [](Args* a) ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return a->self->closed_ || a->self->last_sequence_ > a->after_sequence ||
           a->self->live_version_ > a->after_live;
  };
  mu_.AwaitWithTimeout(absl::Condition(+changed, &args), timeout);
}

}  // namespace hl::coordinator
