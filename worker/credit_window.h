// The worker's side of the credit protocol (worker.proto): it grants slots + prefetch credits in
// its hello and one more per task it lets go of, so it never holds more than slots + prefetch
// tasks.
#pragma once

namespace hl::worker {

// Confined to one thread or guarded by its owner's lock.
class CreditWindow {
 public:
  CreditWindow(int slots, int prefetch);

  // Credits of a fresh connection (every earlier grant died with the old stream).
  int Reset();
  int capacity() const { return capacity_; }
  int held() const { return held_; }

  // A task arrived. False when it exceeds the credits granted: the task must be refused (returned
  // at once with an error), never queued.
  [[nodiscard]] bool Accept();
  // A held task finished, failed or was cancelled: returns the credits to grant with its result.
  int Release();

 private:
  int capacity_;
  int held_ = 0;
};

}  // namespace hl::worker
