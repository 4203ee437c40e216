#include "worker/task_runner.h"

#include <google/protobuf/arena.h>
#include <tbb/global_control.h>

#include <memory>
#include <thread>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "codec/codec.h"
#include "core/layout/engine.h"
#include "store/store_service.h"

namespace hl::worker {
namespace {

void RunShard(const v1::ShardTask& shard, PriorAccess& priors, v1::TaskResult* result) {
  const layout::LayoutOptions options = codec::LayoutOptionsFromProto(shard.layout());
  google::protobuf::Arena arena;  // each unit's decoded room, dropped at once
  for (const auto& unit : shard.units()) {
    arena.Reset();
    v1::UnitOutcome* out = result->add_units();
    out->set_unit(unit.unit());
    v1::Room& encoded = *google::protobuf::Arena::CreateMessage<v1::Room>(&arena);
    if (!encoded.ParseFromString(unit.room())) {
      codec::StatusToErrorInfo(absl::InvalidArgumentError(
                                   absl::StrCat("unit ", unit.unit(), ": room: cannot be parsed")),
                               out->mutable_error());
      continue;
    }
    absl::StatusOr<scene::Room> room = codec::RoomFromProto(
        encoded, shard.rooms_validated() ? codec::Validation::kTrusted : codec::Validation::kCheck);
    if (!room.ok()) {
      codec::StatusToErrorInfo(room.status(), out->mutable_error());
      continue;
    }
    priors.Prefetch(*room);
    absl::StatusOr<layout::LayoutOutcome> outcome =
        layout::LayoutRoom(*room, priors.source(), options, unit.seed());
    if (!outcome.ok() && store::IsInfrastructureError(outcome.status())) {
      // Not this room's fault: the task stops here and its unanswered units go back to the
      // coordinator's queue without an attempt charged to them.
      result->mutable_units()->RemoveLast();
      result->set_infrastructure(true);
      codec::StatusToErrorInfo(outcome.status(), result->mutable_error());
      return;
    }
    if (!outcome.ok()) {
      // Every room error names the room.
      const std::string prefix = absl::StrCat("room '", room->id, "': ");
      absl::string_view message = outcome.status().message();
      codec::StatusToErrorInfo(
          absl::StartsWith(message, prefix)
              ? outcome.status()
              : absl::Status(outcome.status().code(), absl::StrCat(prefix, message)),
          out->mutable_error());
      continue;
    }
    if (!outcome->missing_hyper.empty()) {
      for (const auto& key : outcome->missing_hyper)
        codec::HyperKeyToProto(key, out->add_missing_hyper());
      continue;
    }
    outcome->layout.layout_index = unit.layout_index();
    codec::RoomLayoutToProto(outcome->layout, out->mutable_layout());
  }
}

absl::Status RunHyper(const v1::HyperTask& task, PriorAccess& priors,
                      const priors::HyperOptions& hyper) {
  const priors::HyperKey key = codec::HyperKeyFromProto(task.key());
  absl::StatusOr<priors::HyperRelation> relation =
      priors::GenerateHyperRelation(key, priors.source(), hyper, task.seed());
  if (!relation.ok()) return relation.status();
  relation->prior_version = task.prior_version();
  return priors.PutHyper(*relation);
}

}  // namespace

v1::TaskResult RunTask(const v1::Task& task, PriorAccess& priors,
                       const priors::HyperOptions& hyper) {
  const absl::Time start = absl::Now();
  v1::TaskResult result;
  result.set_task_id(task.task_id());
  switch (task.kind_case()) {
    case v1::Task::kShard:
      RunShard(task.shard(), priors, &result);
      break;
    case v1::Task::kHyper: {
      absl::Status s = RunHyper(task.hyper(), priors, hyper);
      if (!s.ok()) codec::StatusToErrorInfo(s, result.mutable_error());
      if (store::IsInfrastructureError(s)) result.set_infrastructure(true);
      break;
    }
    case v1::Task::kNoop:
      break;
    default:
      codec::StatusToErrorInfo(
          absl::InvalidArgumentError(absl::StrCat("task ", task.task_id(), ": no kind")),
          result.mutable_error());
  }
  result.set_run_us(absl::ToInt64Microseconds(absl::Now() - start));
  return result;
}

namespace {

// TBB's worker threads are process-wide, one fewer than the cores by default; arenas without a
// master slot (ours) only get those. Every runner's slots must be served at once, whatever the
// number of runners in the process (embedded mode has one per core), so the limit is raised to
// the sum of the slots while they exist.
class ThreadBudget {
 public:
  static ThreadBudget& Get() {
    static auto* budget = new ThreadBudget();
    return *budget;
  }
  void Add(int slots) {
    hl::base::MutexLock lock(&mu_);
    total_ += slots;
    Apply();
  }
  void Remove(int slots) {
    hl::base::MutexLock lock(&mu_);
    total_ -= slots;
    Apply();
  }

 private:
  void Apply() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    control_.reset();  // the smallest active limit wins: drop the old one first
    const int wanted =
        std::max<int>(total_ + 1, static_cast<int>(std::thread::hardware_concurrency()));
    control_ =
        std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, wanted);
  }

  hl::base::Mutex mu_;
  int total_ ABSL_GUARDED_BY(mu_) = 0;
  std::unique_ptr<tbb::global_control> control_ ABSL_GUARDED_BY(mu_);
};

}  // namespace

TaskRunner::TaskRunner(int slots, priors::HyperOptions hyper)
    : slots_(std::max(1, slots)),
      hyper_(hyper),
      arena_(std::max(1, slots), /*reserved_for_masters=*/0) {
  ThreadBudget::Get().Add(slots_);
}

TaskRunner::~TaskRunner() {
  Drain();
  ThreadBudget::Get().Remove(slots_);
}

void TaskRunner::Submit(v1::Task task, std::shared_ptr<PriorAccess> priors,
                        std::function<void(v1::TaskResult)> done) {
  ++pending_;
  // The task's captures are handed over inside oneTBB, which ThreadSanitizer cannot see.
  base::HappensBefore(&pending_);
  arena_.enqueue(
      [this, task = std::move(task), priors = std::move(priors), done = std::move(done)] {
        base::HappensAfter(&pending_);
        bool cancelled;
        {
          hl::base::MutexLock lock(&mu_);
          cancelled = cancelled_.erase(task.task_id()) > 0;
        }
        v1::TaskResult result;
        if (!priors && !cancelled) {
          result.set_task_id(task.task_id());
          result.set_infrastructure(true);
          codec::StatusToErrorInfo(absl::UnavailableError(absl::StrCat(
                                       "task ", task.task_id(), ": the worker has no prior store")),
                                   result.mutable_error());
        } else if (cancelled) {
          result.set_task_id(task.task_id());
          codec::StatusToErrorInfo(
              absl::CancelledError(absl::StrCat("task ", task.task_id(), " cancelled")),
              result.mutable_error());
        } else {
          ++running_;
          result = RunTask(task, *priors, hyper_);
          --running_;
        }
        done(std::move(result));
        --pending_;
      });
}

void TaskRunner::Cancel(uint64_t task_id) {
  hl::base::MutexLock lock(&mu_);
  cancelled_.insert(task_id);
}

void TaskRunner::Drain() {
  while (pending_.load() > 0) absl::SleepFor(absl::Milliseconds(1));
}

}  // namespace hl::worker
