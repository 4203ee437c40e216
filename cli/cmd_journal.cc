// `hyperlayout journal verify|salvage --state DIR`: an operator's look at a coordinator journal
// that may be damaged, and the repair that keeps every readable entry
// (coordinator/journal_check.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "coordinator/journal_check.h"

namespace hl::cli {
namespace {

struct JournalFlags {
  std::string state;
};

void PrintCheck(const std::string& dir, const coordinator::JournalCheck& check) {
  absl::PrintF("journal %s: %d entries read, %d jobs, %d damaged\n", dir, check.entries,
               check.jobs.size(), check.damaged_jobs());
  for (const std::string& d : check.damage) absl::PrintF("damage: %s\n", d);
  for (const coordinator::JournalJobCheck& job : check.jobs) {
    absl::PrintF("job %s: %s%s, %d rooms, %d events: %s\n", job.job_id, job.state,
                 job.sealed ? " sealed" : "", job.rooms, job.events,
                 job.damage.empty() ? "whole"
                 : job.salvaged     ? "failed by a salvage: " + job.damage
                                    : "DAMAGED: " + job.damage);
  }
}

int RunVerify(const JournalFlags& flags) {
  absl::StatusOr<coordinator::JournalCheck> check = coordinator::VerifyJournal(flags.state);
  if (!check.ok()) {
    absl::FPrintF(stderr, "journal verify: %s\n", check.status().ToString());
    return 1;
  }
  PrintCheck(flags.state, *check);
  if (check->whole()) return 0;
  absl::FPrintF(stderr,
                "journal verify: the journal is damaged; with the coordinator stopped, "
                "`hyperlayout journal salvage --state %s` keeps every readable entry\n",
                flags.state);
  return 1;
}

int RunSalvage(const JournalFlags& flags) {
  absl::StatusOr<coordinator::SalvageReport> report = coordinator::SalvageJournal(flags.state);
  if (!report.ok()) {
    absl::FPrintF(stderr, "journal salvage: %s\n", report.status().ToString());
    return 1;
  }
  PrintCheck(flags.state, report->found);
  absl::PrintF(
      "salvaged: %d entries kept in %s; the damaged journal is %s. The coordinator fails the %d "
      "damaged jobs (DATA_LOSS, their results so far stay readable) and resumes the others.\n",
      report->kept, flags.state, report->damaged_copy, report->found.damaged_jobs());
  return 0;
}

HL_REGISTER_COMMAND("journal", 65, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<JournalFlags>();
  CLI::App* journal =
      app.add_subcommand("journal", "Check a coordinator's journal, or salvage a damaged one");
  journal->require_subcommand(1);
  CLI::App* verify = journal->add_subcommand(
      "verify", "Read every table and entry; list each job, whole or damaged (exit 1: damaged)");
  verify->add_option("--state", flags->state, "The coordinator's --state directory")->required();
  verify->callback([flags, &exit_code] { exit_code = RunVerify(*flags); });
  CLI::App* salvage = journal->add_subcommand(
      "salvage",
      "With the coordinator stopped: keep every readable entry in a new journal (the damaged "
      "one is kept as DIR.damaged-<time>); the damaged jobs then fail, the others resume");
  salvage->add_option("--state", flags->state, "The coordinator's --state directory")->required();
  salvage->callback([flags, &exit_code] { exit_code = RunSalvage(*flags); });
});

}  // namespace
}  // namespace hl::cli
