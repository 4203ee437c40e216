// The coordinator's journal (design 5, persistence): jobs, their rooms, attempts and durable
// events, and the generated hyper-relation keys, in the coordinator's own RocksDB (--state DIR), so
// that a restarted coordinator resumes its unfinished jobs and clients re-attach by sequence
// number.
//
// Keys (bytewise ordered, so a prefix scan returns a job's entries in order):
//   j/<job>                      JobRecord
//   r/<job>/<room index:%010d>   JournalRoom
//   e/<job>/<sequence:%016d>     JobEvent
//   a/<job>/<unit:%010d>         attempts used so far (decimal text)
//   h/<version:%020d>/<key>      HyperDoneRecord
//   d/<job>                      why a salvaged job is damaged (text): it is recovered as failed
//   p/probe                      a write that tells whether the journal is writable again
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "coordinator/hyper_registry.h"
#include "hyperlayout/v1/cluster.pb.h"
#include "hyperlayout/v1/journal.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Thread-safe. Writes are not synced to disk one by one (the write-ahead log survives a killed
// process; a machine crash may lose the last writes, which are then redone).
//
// The journal is the source of truth of the coordinator's jobs: the scheduler keeps in memory only
// what is in flight, and reads a job's rooms when they are dispatched and its events when a client
// re-attaches (GetRoom, ReadEvents). Every read is built on one primitive, Scan, so a journal is
// its writes and Scan (Get, a point read, is Scan unless a journal has a faster way).
class Journal {
 public:
  virtual ~Journal() = default;

  [[nodiscard]] virtual absl::Status PutJob(const v1::JobRecord& job) = 0;
  [[nodiscard]] virtual absl::Status PutRoom(absl::string_view job_id, int room_index,
                                             const v1::JournalRoom& room) = 0;
  [[nodiscard]] virtual absl::Status PutEvent(absl::string_view job_id,
                                              const v1::JobEvent& event) = 0;
  // Several rooms (indices first_index, first_index + 1, ...) or events of one job in one write:
  // one log append instead of one each. On an error some may have been written, none is to be
  // published. The defaults write them one by one.
  [[nodiscard]] virtual absl::Status PutRooms(absl::string_view job_id, int first_index,
                                              const std::vector<const v1::JournalRoom*>& rooms);
  [[nodiscard]] virtual absl::Status PutEvents(absl::string_view job_id,
                                               const std::vector<const v1::JobEvent*>& events);
  [[nodiscard]] virtual absl::Status PutAttempts(absl::string_view job_id, int unit,
                                                 int attempts) = 0;
  [[nodiscard]] virtual absl::Status PutHyperDone(const v1::HyperDoneRecord& record) = 0;
  // Deletes the h/ records of these generations (HyperTaskRegistry forgot them).
  [[nodiscard]] virtual absl::Status DeleteHyperDone(
      const std::vector<HyperRecordKey>& records) = 0;
  // Deletes every entry of job `job_id` (j/, r/, e/, a/ and d/ keys) and compacts their key
  // ranges, so that the space on disk goes too (retention of finished jobs).
  [[nodiscard]] virtual absl::Status DeleteJob(absl::string_view job_id) = 0;
  // After a failed write (a full disk): makes the journal writable again if it can be (RocksDB
  // stays read-only after such an error until resumed). OK when writes may be retried.
  [[nodiscard]] virtual absl::Status Resume() { return absl::OkStatus(); }
  // Moves what the journal buffers in memory to disk (RocksDB: its memtables), so that the memory
  // goes back to the allocator: for a coordinator that has gone idle. Durability does not depend
  // on it (every write is in the log first).
  [[nodiscard]] virtual absl::Status Flush() { return absl::OkStatus(); }

  // Calls `entry` with every stored entry whose key is in [begin, end) (`end` empty: to the last
  // key), in bytewise key order, until it returns false. An entry that cannot be read ends the
  // scan with its error.
  using EntryFn = std::function<bool(absl::string_view key, absl::string_view value)>;
  [[nodiscard]] virtual absl::Status Scan(absl::string_view begin, absl::string_view end,
                                          const EntryFn& entry) const = 0;
  // The value of `key` into `*value`; NotFound when there is none.
  [[nodiscard]] virtual absl::Status Get(absl::string_view key, std::string* value) const;

  // What an entry decodes to (DecodeJournalEntry).
  struct Visitor {
    std::function<void(const v1::JobRecord&)> job;
    std::function<void(const std::string& job_id, int room_index, v1::JournalRoom room)> room;
    std::function<void(const std::string& job_id, v1::JobEvent event)> event;
    std::function<void(const std::string& job_id, int unit, int attempts)> attempts;
    std::function<void(const v1::HyperDoneRecord&)> hyper;
    std::function<void(const std::string& job_id, const std::string& why)> damaged;
    // An entry that cannot be decoded (DataLoss naming its key). Set: the replay goes on past it;
    // unset: the replay stops with that error.
    std::function<void(const std::string& key, const absl::Status& error)> corrupt;
  };
  // Replays everything, jobs in id order, each job's rooms, events and attempts in key order
  // (`hyperlayout journal verify` and tests).
  [[nodiscard]] absl::Status Replay(const Visitor& visitor) const;
  // What recovery reads whatever the history: every job record, damage mark and generated
  // hyper-relation key (j/, d/ and h/ entries), not the jobs' rooms and events.
  [[nodiscard]] absl::Status ReplayJobs(const Visitor& visitor) const;
  // One job's rooms, events and attempts, in that order, each in key order.
  [[nodiscard]] absl::Status ReplayJob(absl::string_view job_id, const Visitor& visitor) const;

  // The record of job `job_id`: NotFound when the journal lacks it, DataLoss naming the key when
  // it cannot be parsed.
  [[nodiscard]] absl::StatusOr<v1::JobRecord> GetJob(absl::string_view job_id) const;
  // Room `room_index` of job `job_id`: NotFound when the journal lacks it, DataLoss naming the key
  // when it cannot be parsed.
  [[nodiscard]] absl::StatusOr<v1::JournalRoom> GetRoom(absl::string_view job_id,
                                                        int room_index) const;
  // Up to `max` events of job `job_id` with sequence >= `from`, in sequence order. DataLoss naming
  // the key of an event that cannot be parsed.
  [[nodiscard]] absl::StatusOr<std::vector<v1::JobEvent>> ReadEvents(absl::string_view job_id,
                                                                     uint64_t from,
                                                                     size_t max) const;

 private:
  absl::Status ReplayRange(absl::string_view begin, absl::string_view end,
                           const Visitor& visitor) const;
};

// Decodes one stored entry (as Replay reads it from the journal, keys as above) and hands it to
// `visitor`. DataLoss naming the key for a key or value that cannot be parsed. What the
// coordinator's recovery (Scheduler::Recover) reads, whatever the bytes on disk.
[[nodiscard]] absl::Status DecodeJournalEntry(absl::string_view key, absl::string_view value,
                                              const Journal::Visitor& visitor);

// The job a journal key belongs to ("j/<job>", "d/<job>", "<kind>/<job>/<number>"); empty for the
// keys of no job (h/, p/probe) and for keys of no known shape.
std::string JobOfJournalKey(absl::string_view key);

// Whether one job's entries are whole, as far as they tell: its record is there; when it is
// sealed, its rooms are 0 .. record.rooms - 1; its events are numbered 1, 2, ... without a gap,
// and a finished job with rooms has events.
// `room_indices` and `sequences` ascending. DataLoss naming the job and what is missing.
[[nodiscard]] absl::Status CheckJobEntries(const std::string& job_id, const v1::JobRecord* record,
                                           const std::vector<int>& room_indices,
                                           const std::vector<uint64_t>& sequences);

// The RocksDB journal in directory `dir` (created when absent). A write-ahead log damaged
// anywhere but in its last record (a write cut by a crash), or a damaged table read by Replay,
// is DataLoss naming the file and `hyperlayout journal salvage` (coordinator/journal_check.h).
[[nodiscard]] absl::StatusOr<std::unique_ptr<Journal>> OpenRocksDbJournal(const std::string& dir);
// A journal in memory (lost with the process): for embedded runs without --state and for tests.
// Thread-safe.
std::unique_ptr<Journal> NewMemoryJournal();

}  // namespace hl::coordinator
