// A single thread draining a queue of closures: the coordinator's scheduling state lives on it, so
// that state needs no locks (every access is a closure posted here).
#pragma once

#include <deque>
#include <functional>
#include <thread>

#include "core/base/mutex.h"

namespace hl::coordinator {

// Thread-safe: Post from any thread; closures run one at a time, in posting order, on the
// executor's own thread.
class SerialExecutor {
 public:
  SerialExecutor();
  // Runs the closures already posted, then joins the thread.
  ~SerialExecutor();
  SerialExecutor(const SerialExecutor&) = delete;
  SerialExecutor& operator=(const SerialExecutor&) = delete;

  // Closures posted after Shutdown() are dropped.
  void Post(std::function<void()> fn);
  // Posts `fn` and waits until it has run. Must not be called from the executor's thread.
  void RunSync(std::function<void()> fn);
  bool InExecutorThread() const { return std::this_thread::get_id() == thread_.get_id(); }
  // Closures posted and not yet started.
  size_t queued() const;
  void Shutdown();

 private:
  void Loop();
  bool HasWork() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return stopping_ || !queue_.empty(); }

  mutable hl::base::Mutex mu_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace hl::coordinator
