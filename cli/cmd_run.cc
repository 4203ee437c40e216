// `hyperlayout run`: the embedded default (design 5). Generates the default corpus, learns its
// priors into --var (reused when present and matching), starts coordinator, store service and one
// worker per core in this process over in-process channels, lays out the corpus rooms and writes
// --out: layouts/, previews/, stats.json and index.html.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "cli/command.h"
#include "cli/embedded.h"
#include "cli/job_console.h"
#include "coordinator/job_client.h"
#include "coordinator/job_input.h"
#include "core/base/env.h"
#include "core/base/status_macros.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "report/report_writer.h"
#include "spdlog/spdlog.h"
#include "store/caching_prior_source.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

namespace fs = std::filesystem;

struct RunFlags {
  int rooms = 1000;
  uint64_t seed = 1;
  std::string out = "out";
  std::string var = "var/hyperlayout";
  int workers = 0;
  int layouts_per_room = 1;
  bool no_previews = false;
  bool overwrite = false;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The corpus in <var>/corpus, written unless the one there was generated with the same options.
absl::Status EnsureCorpus(const RunFlags& flags, const std::string& dir) {
  const std::string want = absl::StrFormat("rooms=%d seed=%d", flags.rooms, flags.seed);
  base::Env& env = *base::Env::Default();
  const std::string stamp = dir + "/corpus-options.txt";
  const std::string have = env.ReadFile(stamp).value_or("");
  if (absl::StripTrailingAsciiWhitespace(have) == want &&
      fs::exists(fs::path(dir) / "models.json")) {
    return absl::OkStatus();
  }
  const auto start = std::chrono::steady_clock::now();
  corpus::CorpusOptions options;
  options.rooms = flags.rooms;
  options.seed = flags.seed;
  HL_RETURN_IF_ERROR(corpus::WriteCorpus(corpus::GenerateCorpus(options), dir));
  HL_RETURN_IF_ERROR(env.WriteFileAtomically(stamp, want + "\n"));
  absl::PrintF("run: generated the default corpus (%d rooms) in %s (%.2f s)\n", flags.rooms, dir,
               SecondsSince(start));
  return absl::OkStatus();
}

// Learns the corpus' priors into `store` unless its current version was learnt from the same
// corpus.
absl::Status EnsurePriors(const RunFlags& flags, const std::string& corpus_dir,
                          store::PriorStore& store) {
  const priors::LearnOptions learn;
  const std::string digest =
      absl::StrFormat("default corpus rooms=%d seed=%d", flags.rooms, flags.seed);
  const std::string params = store::DescribeLearnOptions(learn);
  absl::StatusOr<store::StoreMeta> meta = store.GetMeta();
  if (meta.ok() && meta->version != 0 && meta->corpus_digest == digest &&
      meta->learn_params == params) {
    absl::PrintF("run: reusing priors version %d\n", meta->version);
    return absl::OkStatus();
  }
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<corpus::Corpus> corpus = corpus::ReadCorpus(corpus_dir);
  if (!corpus.ok()) return corpus.status();
  const priors::LearnedPriors learned = priors::LearnPriors(corpus->rooms, corpus->catalog, learn);
  store::PublishOptions publish;
  publish.learn_params = params;
  publish.corpus_digest = digest;
  absl::StatusOr<store::PublishReport> report =
      store::PublishLearnedPriors(store, learned, corpus->catalog, publish);
  if (!report.ok()) return report.status();
  absl::PrintF("run: learnt %d pairwise priors from %d rooms into version %d (%.2f s)\n",
               report->pairwise, corpus->rooms.size(), report->meta.version, SecondsSince(start));
  return absl::OkStatus();
}

int RunEmbedded(const RunFlags& flags) {
  spdlog::set_level(spdlog::level::warn);  // one process: the component logs are noise here
  if (absl::Status s = report::PrepareOutDir(flags.out, flags.overwrite); !s.ok()) {
    absl::FPrintF(stderr, "run: %s\n", s.message());
    return 1;
  }
  const std::string corpus_dir = (fs::path(flags.var) / "corpus").string();
  const std::string priors_dir = (fs::path(flags.var) / "priors").string();
  std::error_code ec;
  fs::create_directories(flags.var, ec);
  if (absl::Status s = EnsureCorpus(flags, corpus_dir); !s.ok()) {
    absl::FPrintF(stderr, "run: corpus: %s\n", s.ToString());
    return 1;
  }
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened = store::OpenRocksDbStore(priors_dir);
  if (!opened.ok()) {
    absl::FPrintF(stderr, "run: %s\n", opened.status().ToString());
    return 1;
  }
  store::PriorStore& prior_store = **opened;
  if (absl::Status s = EnsurePriors(flags, corpus_dir, prior_store); !s.ok()) {
    absl::FPrintF(stderr, "run: priors: %s\n", s.ToString());
    return 1;
  }
  // The corpus's rooms are read a document at a time as the job goes.
  absl::StatusOr<std::unique_ptr<coordinator::JobInput>> input =
      coordinator::OpenPathInput((fs::path(corpus_dir) / "rooms").string());
  if (!input.ok()) {
    absl::FPrintF(stderr, "run: %s\n", input.status().ToString());
    return 1;
  }

  coordinator::EmbeddedOptions options;
  options.workers = flags.workers;
  absl::StatusOr<std::unique_ptr<coordinator::EmbeddedCluster>> cluster =
      coordinator::EmbeddedCluster::Start(&prior_store, options);
  if (!cluster.ok()) {
    absl::FPrintF(stderr, "run: %s\n", cluster.status().ToString());
    return 1;
  }
  absl::PrintF("run: embedded cluster with %d workers, laying out %d rooms\n",
               (*cluster)->workers(), flags.rooms);
  std::fflush(stdout);

  const store::CachingPriorSource previews(&prior_store);
  coordinator::JobClientOptions client;
  client.job.set_seed(flags.seed);
  client.job.set_layouts_per_room(flags.layouts_per_room);
  client.out_dir = flags.out;
  client.save_events = false;  // the in-process job ends with this process: nothing to resume
  client.previews = !flags.no_previews;
  JobConsole console("run", isatty(STDERR_FILENO) != 0, /*print_events=*/false);
  console.Attach(client);
  absl::StatusOr<coordinator::JobClientReport> report =
      coordinator::RunJobClient((*cluster)->channel(), **input, &previews, client);
  console.Finish();
  const int workers = (*cluster)->workers();
  cluster->reset();
  if (!report.ok()) {
    absl::FPrintF(stderr, "run: %s\n", report.status().ToString());
    return 1;
  }
  const layout::RecordTotals totals = layout::Totals(report->records);
  report::IndexPage page;
  page.records = report->records;
  page.layouts_per_room = flags.layouts_per_room;
  page.seconds = report->seconds;
  page.workers = workers;
  page.previews = !flags.no_previews;
  page.summary = absl::StrFormat(
      "%d room layouts (%d failed), %d objects discarded, %d hyper-relations generated, %.2f s on "
      "%d workers "
      "(%.0f rooms/s), seed %d.",
      report->records.size(), report->records.size() - totals.rooms_ok, totals.objects_discarded,
      report->summary.hyper_generated(), report->seconds, workers,
      report->seconds > 0 ? report->records.size() / report->seconds : 0.0, flags.seed);
  if (absl::Status s = report::WriteReport(flags.out, page); !s.ok()) {
    absl::FPrintF(stderr, "run: %s\n", s.ToString());
    return 1;
  }
  absl::PrintF("run: %s\n", page.summary);
  absl::PrintF("%s", layout::CrowdingTable(layout::BucketByCrowding(report->records)));
  absl::PrintF(
      "run: wrote %s/index.html (open it in a browser), layouts/, previews/, scenes/, "
      "stats.json\n",
      flags.out);
  return 0;
}

HL_REGISTER_COMMAND("run", 5, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<RunFlags>();
  CLI::App* sub = app.add_subcommand(
      "run", "The main job: default corpus, priors, embedded cluster, layouts and out/index.html");
  sub->add_option("--rooms", flags->rooms, "Rooms of the default corpus to generate and lay out")
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", flags->seed, "Corpus and job seed");
  sub->add_option("--out", flags->out, "Output directory");
  sub->add_option("--var", flags->var, "Corpus and prior store directory (reused when matching)");
  sub->add_option("--workers", flags->workers, "Embedded workers (0: one per core)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--layouts-per-room", flags->layouts_per_room, "Layouts per room")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--no-previews", flags->no_previews,
                "Do not write previews/*.svg and scenes/*.js (the 3D views)");
  sub->add_flag("--overwrite", flags->overwrite,
                "Replace the report in a non-empty --out (refused otherwise)");
  sub->callback([flags, &exit_code] { exit_code = RunEmbedded(*flags); });
});

}  // namespace
}  // namespace hl::cli
