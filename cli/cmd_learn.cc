// `hyperlayout learn`: learns pairwise priors, pattern chains and wall priors from a corpus folder
// (as written by `hyperlayout corpus`) into a prior store as a new version (store/publish.h).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

struct LearnFlags {
  std::string corpus;
  std::string store;
  bool if_empty = false;
  priors::LearnOptions options;
};

// The current prior version of the store at `dir`: 0 when there is none yet (no folder, an empty
// one, or a store never published to).
absl::StatusOr<uint64_t> CurrentVersion(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::exists(dir, ec) || std::filesystem::is_empty(dir, ec)) return 0;
  store::RocksDbStoreOptions options;
  options.create_if_missing = false;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened = store::OpenRocksDbStore(dir, options);
  if (!opened.ok()) return opened.status();
  return (*opened)->version();
}

// FNV-1a 64 over the corpus files (models.json, rooms/*.json sorted by name): names and bytes.
// Identifies the input a version was learnt from; not a security digest.
std::string CorpusDigest(const std::string& dir) {
  base::Env& env = *base::Env::Default();
  std::vector<std::string> files = {dir + "/models.json"};
  absl::StatusOr<std::vector<std::string>> rooms = env.ListJsonFiles(dir + "/rooms");
  if (rooms.ok()) files.insert(files.end(), rooms->begin(), rooms->end());
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const char* data, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(data[i]);
      h *= 1099511628211ull;
    }
  };
  for (const std::string& file : files) {
    const std::string name = std::filesystem::path(file).filename().string();
    mix(name.data(), name.size() + 1);
    const std::string bytes = env.ReadFile(file).value_or("");
    mix(bytes.data(), bytes.size());
  }
  return absl::StrFormat("fnv1a64:%016x files=%d", h, files.size());
}

int RunLearn(const LearnFlags& flags) {
  const auto start = std::chrono::steady_clock::now();
  if (flags.if_empty) {
    absl::StatusOr<uint64_t> version = CurrentVersion(flags.store);
    if (!version.ok()) {
      absl::FPrintF(stderr, "learn: %s\n", version.status().ToString());
      return 1;
    }
    if (*version != 0) {
      absl::PrintF("learn: %s already holds prior version %d: nothing to do (--if-empty)\n",
                   flags.store, *version);
      return 0;
    }
  }
  absl::StatusOr<corpus::Corpus> corpus = corpus::ReadCorpus(flags.corpus);
  if (!corpus.ok()) {
    absl::FPrintF(stderr, "learn: %s\n", corpus.status().ToString());
    return 1;
  }
  for (size_t i = 0; i < corpus->errors.size() && i < 10; ++i) {
    absl::FPrintF(stderr, "learn: skipped: %s\n", corpus->errors[i].message());
  }
  if (corpus->errors.size() > 10) {
    absl::FPrintF(stderr, "learn: ... and %d more skipped inputs\n", corpus->errors.size() - 10);
  }
  const auto read_at = std::chrono::steady_clock::now();

  const priors::LearnedPriors learned =
      priors::LearnPriors(corpus->rooms, corpus->catalog, flags.options);
  const priors::LearnReport& r = learned.report;
  for (const auto& message : r.room_errors)
    absl::FPrintF(stderr, "learn: invalid room: %s\n", message);

  store::RocksDbStoreOptions store_options;
  store_options.create_if_missing = true;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
      store::OpenRocksDbStore(flags.store, store_options);
  if (!opened.ok()) {
    absl::FPrintF(stderr, "learn: %s\n", opened.status().ToString());
    return 1;
  }
  const auto write_start = std::chrono::steady_clock::now();
  store::PublishOptions publish;
  publish.learn_params = store::DescribeLearnOptions(flags.options);
  publish.corpus_digest = CorpusDigest(flags.corpus);
  absl::StatusOr<store::PublishReport> published =
      store::PublishLearnedPriors(**opened, learned, corpus->catalog, publish);
  if (!published.ok()) {
    absl::FPrintF(stderr, "learn: %s\n", published.status().ToString());
    return 1;
  }
  const auto end = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  absl::PrintF("learn: %s -> %s, prior version %d\n", flags.corpus, flags.store,
               published->meta.version);
  absl::PrintF("  rooms        %8d read, %d invalid, %d inputs skipped\n", r.rooms, r.rooms_invalid,
               corpus->errors.size());
  absl::PrintF("  objects      %8d (%d of unknown models), %d object pairs\n", r.objects,
               r.objects_unknown_model, r.object_pairs);
  absl::PrintF("  model pairs  %8d seen, %d below support %d, %d all noise\n", r.model_pairs_seen,
               r.model_pairs_below_support, flags.options.min_support, r.model_pairs_all_noise);
  absl::PrintF("  pairs        %8d pairwise priors\n", r.pairs);
  absl::PrintF("  samples      %8d in, %d kept, %d removed (%.2f %%)\n", r.samples, r.samples_kept,
               r.samples_removed, r.samples > 0 ? 100.0 * r.samples_removed / r.samples : 0.0);
  absl::PrintF("  chains       %8d pattern chains over %d pairs\n", r.chains,
               learned.chains.size());
  absl::PrintF("  wall priors  %8d models, %d samples\n", r.wall_priors, r.wall_samples);
  absl::PrintF("  models       %8d written\n", published->models);
  absl::PrintF(
      "  time         read %.3f s, learn %.3f s (extract %.3f, denoise %.3f, chains %.3f, wall "
      "%.3f), "
      "store %.3f s in %d batches, total %.3f s\n",
      secs(start, read_at), r.total_s, r.extract_s, r.denoise_s, r.chains_s, r.wall_s,
      secs(write_start, end), published->batches, secs(start, end));
  return 0;
}

HL_REGISTER_COMMAND("learn", 20, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<LearnFlags>();
  CLI::App* sub =
      app.add_subcommand("learn", "Learn priors from a corpus folder into a prior store");
  sub->add_option("--corpus", flags->corpus, "Corpus folder: rooms/*.json and models.json")
      ->required();
  sub->add_option("--store", flags->store, "Prior store directory (RocksDB; created if missing)")
      ->required();
  sub->add_flag("--if-empty", flags->if_empty,
                "Learn only when --store holds no prior version yet; else exit 0 at once, the "
                "corpus unread (bootstraps a store once, e.g. from an init container)");
  sub->add_option("--max-pair-distance", flags->options.max_pair_distance_m,
                  "Pair objects whose centres are this close [m]")
      ->capture_default_str();
  sub->add_option("--min-support", flags->options.min_support, "Drop model pairs seen fewer times")
      ->capture_default_str();
  sub->add_option("--w-theta", flags->options.w_theta, "DPC angle weight [m/rad]")
      ->capture_default_str();
  sub->add_option("--rho-min", flags->options.rho_min,
                  "DPC density threshold (<0: max(2, 2 % of K))")
      ->capture_default_str();
  sub->add_option("--delta-min", flags->options.delta_min, "DPC distance threshold (<0: 2 d_c) [m]")
      ->capture_default_str();
  sub->add_option("--chain-gap", flags->options.chain_gap_m, "Clearance between chained copies [m]")
      ->capture_default_str();
  sub->add_option("--seed", flags->options.seed,
                  "Seed of DPC sampling, chains and wall subsampling")
      ->capture_default_str();
  sub->callback([flags, &exit_code] { exit_code = RunLearn(*flags); });
});

}  // namespace
}  // namespace hl::cli
