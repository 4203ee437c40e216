// What a job client (coordinator/job_client.h) submits, read a document at a time, and the window
// that bounds how much of it the client holds at once.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/room_intake.h"
#include "core/base/mutex.h"
#include "core/formats/dataset_reader.h"

namespace hl::coordinator {

// The documents of a client's input in a fixed order (a folder's file names sorted, a .jsonl
// file's lines), read again from the first on each pass: a submission resumed after a cut reads
// the input from the start and skips the rooms the coordinator has. Every pass yields the same
// documents. Used by one thread at a time.
class JobInput {
 public:
  virtual ~JobInput() = default;
  // Starts a pass at the first document. Errors: the input can no longer be opened.
  [[nodiscard]] virtual absl::Status Rewind() = 0;
  // The next document of the pass (a file or line that cannot be read or parsed is its error, as
  // formats::DatasetReader yields it); nullopt after the last.
  virtual std::optional<formats::DatasetItem> Next() = 0;
};

// `path` as formats::DatasetReader::Open reads it (a folder of *.json files, a .jsonl file, one
// file), a document at a time: memory is one document and a folder's file names. Opened here, so
// that a path with nothing at it is an error before any job exists (NotFound).
[[nodiscard]] absl::StatusOr<std::unique_ptr<JobInput>> OpenPathInput(const std::string& path);
// A dataset already in memory (each document copied as a pass reaches it). `dataset` must outlive
// the input.
std::unique_ptr<JobInput> MemoryInput(const Dataset& dataset);

// Bounds the rooms a job client holds: a document's rooms are admitted before the document is
// submitted and released when its output files are written (every result of its rooms arrived).
// A document larger than the whole window is admitted alone, when nothing else is held.
// Thread-safe.
class RoomWindow {
 public:
  explicit RoomWindow(int64_t rooms) : limit_(rooms) {}

  // Admits `rooms` when they fit beside those held (or nothing is held). True when admitted.
  bool TryAdmit(int64_t rooms);
  enum class Admitted { kYes, kTimedOut, kStopped };
  // Waits up to `timeout` until `rooms`, and at least `free_at_least` rooms, fit (or nothing is
  // held), then admits `rooms`. kStopped (nothing admitted) once Stop was called. A submitter
  // that waits for more than it needs sends its rooms in batches, not one message per result
  // that frees a room.
  Admitted Admit(int64_t rooms, absl::Duration timeout = absl::InfiniteDuration(),
                 int64_t free_at_least = 0);
  void Release(int64_t rooms);
  // Every waiting and later Admit returns kStopped.
  void Stop();

  int64_t limit() const { return limit_; }
  int64_t held() const;
  int64_t max_held() const;  // the peak of held()

 private:
  bool FitsLocked(int64_t rooms) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const int64_t limit_;
  mutable hl::base::Mutex mu_;
  int64_t held_ ABSL_GUARDED_BY(mu_) = 0;
  int64_t max_held_ ABSL_GUARDED_BY(mu_) = 0;
  bool stopped_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace hl::coordinator
