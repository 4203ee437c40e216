#include "coordinator/serial_executor.h"

#include <utility>

#include "core/base/mutex.h"

namespace hl::coordinator {

SerialExecutor::SerialExecutor() : thread_([this] { Loop(); }) {}

SerialExecutor::~SerialExecutor() { Shutdown(); }

void SerialExecutor::Post(std::function<void()> fn) {
  hl::base::MutexLock lock(&mu_);
  if (stopping_) return;
  queue_.push_back(std::move(fn));
}

void SerialExecutor::RunSync(std::function<void()> fn) {
  hl::base::Notification done;
  {
    hl::base::MutexLock lock(&mu_);
    if (stopping_) return;
    queue_.push_back([&] {
      fn();
      done.Notify();
    });
  }
  done.WaitForNotification();
}

size_t SerialExecutor::queued() const {
  hl::base::MutexLock lock(&mu_);
  return queue_.size();
}

void SerialExecutor::Shutdown() {
  {
    hl::base::MutexLock lock(&mu_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  if (thread_.joinable() && !InExecutorThread()) thread_.join();
}

void SerialExecutor::Loop() {
  std::deque<std::function<void()>> batch;
  while (true) {
    {
      hl::base::MutexLock lock(&mu_);
      mu_.Await(absl::Condition(this, &SerialExecutor::HasWork));
      if (queue_.empty() && stopping_) return;
      batch.swap(queue_);
    }
    for (auto& fn : batch) fn();
    batch.clear();
  }
}

}  // namespace hl::coordinator
