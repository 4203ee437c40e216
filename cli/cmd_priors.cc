// `hyperlayout priors import|stats|dump`: manage a prior store (design 4).
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "core/base/status_macros.h"
#include "core/formats/catalog_json.h"
#include "core/formats/reference_priors.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"
#include "store/reference_import.h"
#include "store/rocksdb_store.h"

namespace hl::cli {
namespace {

struct ImportFlags {
  std::string from;
  std::string models;
  std::string store;
  bool denoise = false;
};

struct PriorsFlags {
  std::string store;
  bool json = false;
  std::string dominant;
  bool models = false;
  ImportFlags import;
};

// Exit codes: 0 everything imported, 2 imported with some entries skipped, 1 nothing imported.
int RunImport(const ImportFlags& flags) {
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<formats::CatalogReadResult> catalog = formats::ReadModelCatalog(flags.models);
  if (!catalog.ok()) {
    absl::FPrintF(stderr, "priors import: %s\n", catalog.status().ToString());
    return 1;
  }
  for (const auto& e : catalog->errors)
    absl::FPrintF(stderr, "priors import: skipped: %s\n", e.message());
  absl::StatusOr<formats::ReferencePriors> read = formats::ReadReferencePriors(flags.from);
  if (!read.ok()) {
    absl::FPrintF(stderr, "priors import: %s\n", read.status().ToString());
    return 1;
  }
  for (const auto& e : read->errors)
    absl::FPrintF(stderr, "priors import: skipped: %s\n", e.message());

  store::RocksDbStoreOptions store_options;
  store_options.create_if_missing = true;
  auto opened = store::OpenRocksDbStore(flags.store, store_options);
  if (!opened.ok()) {
    absl::FPrintF(stderr, "priors import: %s\n", opened.status().ToString());
    return 1;
  }
  store::ImportInput input;
  input.pairwise = std::move(read->pairwise);
  input.chains = std::move(read->chains);
  input.hyper = std::move(read->hyper);
  store::ImportOptions options;
  options.denoise = flags.denoise;
  options.learn_params = absl::StrFormat("import denoise=%d", flags.denoise ? 1 : 0);
  std::error_code ec;
  const auto source = std::filesystem::absolute(flags.from, ec);
  options.corpus_digest = "reference:" + (ec ? flags.from : source.lexically_normal().string());
  absl::StatusOr<store::ImportReport> report =
      store::ImportPriors(**opened, catalog->catalog, input, options);
  if (!report.ok()) {
    absl::FPrintF(stderr, "priors import: %s\n", report.status().ToString());
    return 1;
  }
  for (const auto& e : report->errors)
    absl::FPrintF(stderr, "priors import: skipped: %s\n", e.message());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const size_t skipped =
      catalog->errors.size() + static_cast<size_t>(read->skipped) + report->skipped;
  absl::PrintF("priors import: %s -> %s, prior version %d\n", flags.from, flags.store,
               report->meta.version);
  absl::PrintF("  models     %8d\n", report->models);
  absl::PrintF("  pairwise   %8d pairs, %d samples, %d kept, %d removed%s\n", report->pairwise,
               report->samples, report->samples_kept, report->samples_removed,
               flags.denoise ? " (DPC)" : "");
  absl::PrintF("  chains     %8d imported, %d built\n", report->chains_imported,
               report->chains_built);
  absl::PrintF("  hyper      %8d\n", report->hyper);
  absl::PrintF("  skipped    %8d (catalog %d, prior files %d, import checks %d)\n", skipped,
               catalog->errors.size(), read->skipped, report->skipped);
  absl::PrintF("  time       %.3f s\n", seconds);
  return skipped == 0 ? 0 : 2;
}

absl::StatusOr<std::unique_ptr<store::PriorStore>> OpenForReading(const std::string& path) {
  store::RocksDbStoreOptions options;
  options.read_only = true;  // works while a coordinator holds the store open
  return store::OpenRocksDbStore(path, options);
}

std::string StatsJson(const store::StoreStats& stats) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> w(buffer);
  w.StartObject();
  w.Key("version");
  w.Uint64(stats.meta.version);
  w.Key("models");
  w.Uint64(stats.models);
  w.Key("pairwise");
  w.StartArray();
  for (const auto& pair : stats.pairs) {
    w.StartObject();
    w.Key("dominant");
    w.String(pair.dominant.c_str(), static_cast<rapidjson::SizeType>(pair.dominant.size()));
    w.Key("secondary");
    w.String(pair.secondary.c_str(), static_cast<rapidjson::SizeType>(pair.secondary.size()));
    w.Key("count");
    w.Uint(pair.count);
    w.EndObject();
  }
  w.EndArray();
  w.Key("chains");
  w.Uint64(stats.chains);
  w.Key("hyper");
  w.Uint64(stats.hyper);
  w.Key("wall");
  w.Uint64(stats.wall);
  w.EndObject();
  return buffer.GetString();
}

int RunStats(const PriorsFlags& flags) {
  auto store = OpenForReading(flags.store);
  if (!store.ok()) {
    absl::FPrintF(stderr, "priors stats: %s\n", store.status().ToString());
    return 1;
  }
  absl::StatusOr<store::StoreStats> stats = (*store)->Stats();
  if (!stats.ok()) {
    absl::FPrintF(stderr, "priors stats: %s\n", stats.status().ToString());
    return 1;
  }
  if (flags.json) {
    absl::PrintF("%s\n", StatsJson(*stats));
    return 0;
  }
  absl::PrintF("prior store %s, version %d\n", flags.store, stats->meta.version);
  absl::PrintF("  learn params   %s\n",
               stats->meta.learn_params.empty() ? "-" : stats->meta.learn_params);
  absl::PrintF("  corpus digest  %s\n",
               stats->meta.corpus_digest.empty() ? "-" : stats->meta.corpus_digest);
  absl::PrintF("  models         %d\n", stats->models);
  absl::PrintF("  pairwise       %d pairs, %d priors\n", stats->pairwise, stats->pairwise_samples);
  absl::PrintF("  chains         %d\n", stats->chains);
  absl::PrintF("  hyper          %d\n", stats->hyper);
  absl::PrintF("  wall           %d\n", stats->wall);
  absl::PrintF("  %-24s %-24s %8s %8s\n", "dominant", "secondary", "priors", "removed");
  for (const auto& p : stats->pairs) {
    absl::PrintF("  %-24s %-24s %8d %8d\n", p.dominant, p.secondary, p.count, p.removed);
  }
  return 0;
}

absl::Status Dump(const store::PriorStore& store, const PriorsFlags& flags) {
  HL_ASSIGN_OR_RETURN(const store::StoreMeta meta, store.GetMeta());
  absl::PrintF("version %d\nlearn params: %s\ncorpus digest: %s\n", meta.version, meta.learn_params,
               meta.corpus_digest);
  auto print_model = [](const scene::Model& m) {
    absl::PrintF("model %s: %s, tier %s%s, bbox [%.4f %.4f %.4f]..[%.4f %.4f %.4f]\n", m.id,
                 m.category, scene::TierName(m.tier), m.dominant ? ", dominant" : "", m.bbox.min.x,
                 m.bbox.min.y, m.bbox.min.z, m.bbox.max.x, m.bbox.max.y, m.bbox.max.z);
    return absl::OkStatus();
  };
  if (!flags.dominant.empty()) {
    HL_ASSIGN_OR_RETURN(auto model, store.GetModel(flags.dominant));
    if (model) {
      HL_RETURN_IF_ERROR(print_model(*model));
    } else {
      absl::PrintF("model %s: not in the store\n", flags.dominant);
    }
  } else if (flags.models) {
    HL_RETURN_IF_ERROR(store.Visit<hl::store::ModelKind>("", print_model));
  }
  HL_RETURN_IF_ERROR(
      store.Visit<hl::store::PairwiseKind>(flags.dominant, [&](const priors::PairwisePriors& p) {
        absl::PrintF("pairwise %s -> %s: %d priors (%d removed as noise)\n", p.dominant,
                     p.secondary, p.poses.size(), p.samples_removed);
        for (size_t i = 0; i < p.poses.size(); ++i) {
          const auto& t = p.poses[i];
          absl::PrintF("  [%4d] x %8.4f  y %8.4f  z %8.4f  theta %8.4f\n", i, t.x, t.y, t.z,
                       t.theta);
        }
        return absl::OkStatus();
      }));
  HL_RETURN_IF_ERROR(
      store.Visit<hl::store::ChainsKind>(flags.dominant, [&](const priors::PatternChains& c) {
        absl::PrintF("chains %s -> %s: %d chains, capacity %d\n", c.dominant, c.secondary,
                     c.chains.size(), c.Capacity());
        for (size_t i = 0; i < c.chains.size(); ++i) {
          std::string line;
          for (uint32_t index : c.chains[i]) absl::StrAppendFormat(&line, " %d", index);
          absl::PrintF("  [%4d]%s\n", i, line);
        }
        return absl::OkStatus();
      }));
  HL_RETURN_IF_ERROR(
      store.Visit<hl::store::HyperKind>(flags.dominant, [&](const priors::HyperRelation& h) {
        absl::PrintF("hyper %s (version %d): %d hyper-priors\n", h.key.Encode(), h.prior_version,
                     h.priors.size());
        for (size_t i = 0; i < h.priors.size(); ++i) {
          std::string line;
          for (uint32_t index : h.priors[i]) absl::StrAppendFormat(&line, " %d", index);
          absl::PrintF("  [%4d]%s\n", i, line);
        }
        return absl::OkStatus();
      }));
  return store.Visit<hl::store::WallKind>(flags.dominant, [&](const priors::WallPriors& w) {
    absl::PrintF("wall %s: %d samples\n", w.model, w.samples.size());
    for (size_t i = 0; i < w.samples.size(); ++i) {
      absl::PrintF("  [%4d] distance %8.4f  orientation %8.4f\n", i, w.samples[i].distance,
                   w.samples[i].orientation);
    }
    return absl::OkStatus();
  });
}

int RunDump(const PriorsFlags& flags) {
  auto store = OpenForReading(flags.store);
  if (!store.ok()) {
    absl::FPrintF(stderr, "priors dump: %s\n", store.status().ToString());
    return 1;
  }
  if (absl::Status s = Dump(**store, flags); !s.ok()) {
    absl::FPrintF(stderr, "priors dump: %s\n", s.ToString());
    return 1;
  }
  return 0;
}

HL_REGISTER_COMMAND("priors", 30, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<PriorsFlags>();
  CLI::App* priors = app.add_subcommand("priors", "Manage a prior store: import, stats, dump");
  priors->require_subcommand(1);

  CLI::App* import =
      priors->add_subcommand("import", "Import reference priors (pos-orient-3 format)");
  import->add_option("--from", flags->import.from, "Reference prior folder (<dominant>.json, ...)")
      ->required();
  import->add_option("--models", flags->import.models, "Model catalog JSON (models.json form)")
      ->required();
  import->add_option("--store", flags->import.store, "Prior store directory (created if missing)")
      ->required();
  import->add_flag("--denoise", flags->import.denoise,
                   "Run DPC on the imported samples (default: keep all)");
  import->callback([flags, &exit_code] { exit_code = RunImport(flags->import);
});

CLI::App* stats = priors->add_subcommand("stats", "Counts of the store's current version");
stats->add_option("--store", flags->store, "Prior store directory")->required();
stats->add_flag("--json", flags->json, "Print one JSON object");
stats->callback([flags, &exit_code] { exit_code = RunStats(*flags); });

CLI::App* dump = priors->add_subcommand("dump", "List the store's priors");
dump->add_option("--store", flags->store, "Prior store directory")->required();
dump->add_option("--dominant", flags->dominant, "Only this dominant model's priors");
dump->add_flag("--models", flags->models, "Also list every model of the catalog");
dump->callback([flags, &exit_code] { exit_code = RunDump(*flags); });
});

}  // namespace
}  // namespace hl::cli
