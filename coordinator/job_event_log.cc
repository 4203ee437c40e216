#include "coordinator/job_event_log.h"

#include <utility>

namespace hl::coordinator {

uint64_t JobEventLog::Append(v1::JobEvent event) {
  hl::base::MutexLock lock(&mu_);
  if (closed_) return 0;
  uint64_t sequence = events_.size() + 1;
  event.set_sequence(sequence);
  if (event.has_summary()) closed_ = true;
  events_.push_back(std::make_shared<const v1::JobEvent>(std::move(event)));
  return sequence;
}

void JobEventLog::Restore(v1::JobEvent event) {
  hl::base::MutexLock lock(&mu_);
  if (event.sequence() != events_.size() + 1) return;  // journal keys are ordered: never happens
  if (event.has_summary()) closed_ = true;
  events_.push_back(std::make_shared<const v1::JobEvent>(std::move(event)));
}

void JobEventLog::SetLive(const v1::Progress& progress, const v1::StatsSnapshot& stats) {
  hl::base::MutexLock lock(&mu_);
  progress_ = progress;
  stats_ = stats;
  ++live_version_;
}

std::vector<std::shared_ptr<const v1::JobEvent>> JobEventLog::Read(uint64_t from,
                                                                   size_t max) const {
  hl::base::MutexLock lock(&mu_);
  std::vector<std::shared_ptr<const v1::JobEvent>> out;
  size_t begin = from == 0 ? 0 : from - 1;
  for (size_t i = begin; i < events_.size() && out.size() < max; ++i) out.push_back(events_[i]);
  return out;
}

uint64_t JobEventLog::last_sequence() const {
  hl::base::MutexLock lock(&mu_);
  return events_.size();
}

bool JobEventLog::closed() const {
  hl::base::MutexLock lock(&mu_);
  return closed_;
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
    return a->self->closed_ || a->self->events_.size() > a->after_sequence ||
           a->self->live_version_ > a->after_live;
  };
  mu_.AwaitWithTimeout(absl::Condition(+changed, &args), timeout);
}

}  // namespace hl::coordinator
