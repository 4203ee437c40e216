// Mutex, MutexLock, ReaderMutexLock and Notification: Abseil's, made visible to ThreadSanitizer.
//
// Debian's Abseil is built without ThreadSanitizer, so a TSan build cannot see absl::Mutex's
// happens-before edges and reports a race on every member it guards. In TSan builds
// (HL_TSAN_BUILD, set by HL_SANITIZE=thread) these wrappers announce each hand-off with
// __tsan_release / __tsan_acquire on the wrapper's address, and conditions are evaluated only by
// the waiting thread (a condition variable instead of absl's evaluation inside Unlock, which TSan
// would see as an unordered read). In every other build they are absl's calls, inlined.
//
// Thread-safe, like the absl types they wrap. Use these, not absl's, for state shared by threads.
#pragma once

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

#if defined(HL_TSAN_BUILD)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace hl::base {
// Hand-offs through code ThreadSanitizer cannot see (Debian's Abseil and oneTBB are built without
// it): what a thread did before HappensBefore(addr) is visible to a thread after its
// HappensAfter(addr). No-ops outside TSan builds. E.g. before and at the start of a TBB task.
inline void HappensBefore(const void* addr) {
#if defined(HL_TSAN_BUILD)
  __tsan_release(const_cast<void*>(addr));
#endif
}
inline void HappensAfter(const void* addr) {
#if defined(HL_TSAN_BUILD)
  __tsan_acquire(const_cast<void*>(addr));
#endif
}

class ABSL_LOCKABLE Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ABSL_EXCLUSIVE_LOCK_FUNCTION() {
    mu_.Lock();
    HappensAfter(this);
  }
  void Unlock() ABSL_UNLOCK_FUNCTION() {
#if defined(HL_TSAN_BUILD)
    const bool wake = waiters_ > 0;  // read before the release, like every access under the lock
    HappensBefore(this);
    mu_.Unlock();
    if (wake) changed_.SignalAll();
#else
    HappensBefore(this);
    mu_.Unlock();
#endif
  }
  void ReaderLock() ABSL_SHARED_LOCK_FUNCTION() {
    mu_.ReaderLock();
    HappensAfter(this);
  }
  void ReaderUnlock() ABSL_UNLOCK_FUNCTION() {
    HappensBefore(this);
    mu_.ReaderUnlock();
  }
  void AssertHeld() const ABSL_ASSERT_EXCLUSIVE_LOCK() { mu_.AssertHeld(); }

  // Blocks until `cond` holds; the mutex must be held (exclusively) and is held on return.
  void Await(const absl::Condition& cond) {
#if defined(HL_TSAN_BUILD)
    while (!cond.Eval()) WaitForChange(absl::InfiniteFuture());
#else
    mu_.Await(cond);
#endif
  }
  // As Await, for at most `timeout`; returns whether `cond` holds.
  bool AwaitWithTimeout(const absl::Condition& cond, absl::Duration timeout) {
#if defined(HL_TSAN_BUILD)
    const absl::Time deadline = absl::Now() + timeout;
    while (!cond.Eval()) {
      if (absl::Now() >= deadline) return false;
      WaitForChange(deadline);
    }
    return true;
#else
    return mu_.AwaitWithTimeout(cond, timeout);
#endif
  }

 private:
#if defined(HL_TSAN_BUILD)
  void WaitForChange(absl::Time deadline) {
    ++waiters_;
    HappensBefore(this);
    changed_.WaitWithDeadline(&mu_, deadline);
    HappensAfter(this);
    --waiters_;
  }
  absl::CondVar changed_;
  int waiters_ = 0;  // guarded by mu_
#endif
  absl::Mutex mu_;
};

class ABSL_SCOPED_LOCKABLE MutexLock {
 public:
  explicit MutexLock(Mutex* mu) ABSL_EXCLUSIVE_LOCK_FUNCTION(mu) : mu_(mu) { mu_->Lock(); }
  ~MutexLock() ABSL_UNLOCK_FUNCTION() { mu_->Unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex* const mu_;
};

class ABSL_SCOPED_LOCKABLE ReaderMutexLock {
 public:
  explicit ReaderMutexLock(Mutex* mu) ABSL_SHARED_LOCK_FUNCTION(mu) : mu_(mu) { mu_->ReaderLock(); }
  ~ReaderMutexLock() ABSL_UNLOCK_FUNCTION() { mu_->ReaderUnlock(); }
  ReaderMutexLock(const ReaderMutexLock&) = delete;
  ReaderMutexLock& operator=(const ReaderMutexLock&) = delete;

 private:
  Mutex* const mu_;
};

// What the notifying thread did before Notify() is visible to a thread that saw it notified.
class Notification {
 public:
  void Notify() {
    HappensBefore(this);
    n_.Notify();
  }
  bool HasBeenNotified() const {
    const bool notified = n_.HasBeenNotified();
    if (notified) HappensAfter(this);
    return notified;
  }
  void WaitForNotification() const {
    n_.WaitForNotification();
    HappensAfter(this);
  }
  bool WaitForNotificationWithTimeout(absl::Duration timeout) const {
    const bool notified = n_.WaitForNotificationWithTimeout(timeout);
    if (notified) HappensAfter(this);
    return notified;
  }

 private:
  absl::Notification n_;
};

}  // namespace hl::base
