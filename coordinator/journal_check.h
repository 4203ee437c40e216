// An operator's tools for a coordinator journal (--state DIR) that may be damaged (a disk that
// flipped bits, a log cut in the middle): `hyperlayout journal verify` and `journal salvage`.
//
// Verify reads the journal without changing it, while a coordinator may run on it: every table's
// checksums, every entry it can read (a damaged part of a table is skipped past, and a log
// damaged in the middle is read past its damage), and each job's entries (coordinator/journal.h
// CheckJobEntries). Salvage, with no coordinator on the journal, copies every readable entry
// into a new journal, records why each damaged job is damaged (the coordinator then fails those
// jobs with DATA_LOSS and resumes the others), and keeps the damaged journal beside it as
// DIR.damaged-<unix seconds>.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace hl::coordinator {

struct JournalJobCheck {
  std::string job_id;
  std::string state;  // the record's job state ("unknown" when the record is lost)
  bool sealed = false;
  int rooms = 0;          // room entries read
  int events = 0;         // event entries read
  std::string damage;     // why the job is damaged; empty: its entries are whole
  bool salvaged = false;  // the damage was recorded by a salvage: the coordinator fails the job
};

struct JournalCheck {
  int64_t entries = 0;                // entries read
  std::vector<std::string> damage;    // unreadable parts, each naming the file or the keys
  std::vector<JournalJobCheck> jobs;  // in id order
  int damaged_jobs() const;           // damaged and not yet salvaged
  bool whole() const { return damage.empty() && damaged_jobs() == 0; }
};

// NotFound when `dir` holds no journal; DataLoss when not even its manifest can be read.
[[nodiscard]] absl::StatusOr<JournalCheck> VerifyJournal(const std::string& dir);

struct SalvageReport {
  JournalCheck found;        // what the damaged journal held, as VerifyJournal reports it
  int64_t kept = 0;          // entries copied into the new journal
  std::string damaged_copy;  // where the damaged journal is now
};

// FailedPrecondition when a process holds the journal (a coordinator runs on it).
[[nodiscard]] absl::StatusOr<SalvageReport> SalvageJournal(const std::string& dir);

}  // namespace hl::coordinator
