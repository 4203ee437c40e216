// `hyperlayout layout`: lays out SK-format rooms with the priors of a store, in one process, and
// writes layouts/, previews/ and stats.json (design 6).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "pipeline/batch.h"
#include "report/report_writer.h"
#include "store/caching_prior_source.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

// Set by the first Ctrl-C (SIGINT); the second one ends the process as usual.
std::atomic<bool> interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnInterrupt(int) {
  interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
}

struct LayoutFlags {
  std::string store;
  std::string in;
  std::string out = "out";
  uint64_t seed = 1;
  int layouts_per_room = 1;
  std::string hyper = "wait";
  int threads = 0;
  bool no_previews = false;
  bool overwrite = false;
};

int RunLayout(const LayoutFlags& flags) {
  pipeline::BatchOptions options;
  options.seed = flags.seed;
  options.layouts_per_room = flags.layouts_per_room;
  options.threads = flags.threads;
  options.previews = !flags.no_previews;
  if (flags.hyper == "wait") {
    options.layout.hyper = layout::HyperMode::kWait;
  } else if (flags.hyper == "fallback") {
    options.layout.hyper = layout::HyperMode::kFallback;
  } else {
    options.layout.hyper = layout::HyperMode::kOff;
  }
  if (absl::Status s = report::PrepareOutDir(flags.out, flags.overwrite); !s.ok()) {
    absl::FPrintF(stderr, "layout: %s\n", s.message());
    return 1;
  }
  store::RocksDbStoreOptions store_options;
  store_options.create_if_missing = false;
  store_options.require_published = true;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
      store::OpenRocksDbStore(flags.store, store_options);
  if (!opened.ok()) {
    absl::FPrintF(stderr, "layout: %s\n", opened.status().ToString());
    return 1;
  }
  store::PriorStore& prior_store = **opened;
  // Absent hyper-relations are not cached, so a room retried after generating one sees it.
  const store::CachingPriorSource cached(&prior_store);
  const auto start = std::chrono::steady_clock::now();
  std::signal(SIGINT, OnInterrupt);
  options.cancelled = [] { return interrupted.load(std::memory_order_relaxed); };
  // Progress on a terminal only: a line rewritten at most 10 times a second.
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  auto last_shown = start;
  options.progress = [&](const pipeline::BatchProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty || (now - last_shown < std::chrono::milliseconds(100) && p.files_done < p.files))
      return;
    last_shown = now;
    const double s = std::chrono::duration<double>(now - start).count();
    // The lines of a .jsonl file are not counted beforehand.
    const std::string of = p.files > 0 ? absl::StrCat("/", p.files) : "";
    absl::FPrintF(stderr, "\rlayout: %d%s files, %d room layouts (%d failed), %.0f rooms/s ",
                  p.files_done, of, p.layouts_done, p.layouts_failed,
                  s > 0 ? p.layouts_done / s : 0);
  };
  absl::StatusOr<pipeline::BatchReport> report =
      pipeline::LayoutInputs(flags.in, cached, &prior_store, options, flags.out);
  std::signal(SIGINT, SIG_DFL);
  if (tty) absl::FPrintF(stderr, "\n");
  if (!report.ok()) {
    absl::FPrintF(stderr, "layout: %s\n", report.status().ToString());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  constexpr int kErrorsShown = 20;  // every one is in errors.jsonl
  int failed = 0;
  for (const layout::RoomRecord& r : report->records) {
    if (!r.ok && ++failed <= kErrorsShown) absl::FPrintF(stderr, "layout: %s\n", r.error);
  }
  if (failed > kErrorsShown) {
    absl::FPrintF(stderr, "layout: ... and %d more errors (all in %s/errors.jsonl)\n",
                  failed - kErrorsShown, flags.out);
  }
  const layout::RecordTotals totals = layout::Totals(report->records);
  report::IndexPage page;
  page.title = "hyperlayout layout";
  page.records = report->records;
  page.layouts_per_room = flags.layouts_per_room;
  page.seconds = seconds;
  page.previews = options.previews;
  page.summary = absl::StrFormat(
      "%d files of %s, %d room layouts (%d failed), %d objects discarded, %.3f s, seed %d.",
      report->files, flags.in, report->records.size(), report->records.size() - totals.rooms_ok,
      totals.objects_discarded, seconds, flags.seed);
  if (absl::Status s = report::WriteReport(flags.out, page); !s.ok()) {
    absl::FPrintF(stderr, "layout: %s\n", s.ToString());
    return 1;
  }
  absl::PrintF(
      "layout: %d files, %d room layouts (%d failed), %d objects, %d discarded, %.3f s -> "
      "%s/index.html\n",
      report->files, report->records.size(), report->records.size() - totals.rooms_ok,
      totals.objects, totals.objects_discarded, seconds, flags.out);
  absl::PrintF("%s", layout::CrowdingTable(layout::BucketByCrowding(report->records)));
  if (report->interrupted) {
    absl::FPrintF(stderr,
                  "layout: interrupted: %d room layouts of %d files are written to %s (stats.json "
                  "and the report cover them); the other files were not laid out\n",
                  report->records.size(), report->files, flags.out);
    return 130;  // as a shell reports a process ended by SIGINT
  }
  return totals.rooms_ok == static_cast<int>(report->records.size()) ? 0 : 2;
}

HL_REGISTER_COMMAND("layout", 40, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<LayoutFlags>();
  CLI::App* sub =
      app.add_subcommand("layout", "Lay out SK-format rooms with the priors of a store");
  sub->add_option("--store", flags->store, "Prior store directory (RocksDB)")->required();
  sub->add_option("--in", flags->in,
                  "SK-format file, folder of files, or .jsonl file (one document per line)")
      ->required();
  sub->add_option("--out", flags->out,
                  "Output directory (index.html, layouts/, previews/, scenes/, stats.json)")
      ->required();
  sub->add_option("--seed", flags->seed, "Job seed");
  sub->add_option("--layouts-per-room", flags->layouts_per_room, "Layouts per room")
      ->check(CLI::PositiveNumber);
  sub->add_option("--hyper", flags->hyper,
                  "Missing hyper-relations: wait (generate), fallback, off")
      ->check(CLI::IsMember({"wait", "fallback", "off"}));
  sub->add_option("--threads", flags->threads, "Threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-previews", flags->no_previews,
                "Do not write previews/*.svg and scenes/*.js (the 3D views)");
  sub->add_flag("--overwrite", flags->overwrite,
                "Replace the report in a non-empty --out (refused otherwise)");
  sub->callback([flags, &exit_code] { exit_code = RunLayout(*flags); });
});

}  // namespace
}  // namespace hl::cli
