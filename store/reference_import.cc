#include "store/reference_import.h"

#include <map>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "store/internal/batch_writer.h"

namespace hl::store {
namespace {

constexpr size_t kBatchEntries = 512;
constexpr size_t kBatchPoses = 200000;
constexpr int32_t kRemoved = -1;

uint64_t PairSeed(uint64_t seed, absl::string_view dominant, absl::string_view secondary) {
  return base::HashCombine(seed, base::HashString(absl::StrCat(dominant, "|", secondary)));
}

std::string FileOf(const std::vector<std::string>& files, size_t i, const std::string& fallback) {
  return i < files.size() && !files[i].empty() ? files[i] : fallback;
}

// One imported pair: its priors and, for each raw sample index, the kept index or kRemoved.
struct ImportedPair {
  priors::PairwisePriors pairwise;
  std::vector<int32_t> remap;
  bool has_chains = false;
};

using PairMap = std::map<std::pair<std::string, std::string>, ImportedPair>;

}  // namespace

absl::StatusOr<ImportReport> ImportPriors(PriorStore& store, const scene::ModelCatalog& catalog,
                                          const ImportInput& input, const ImportOptions& options) {
  ImportReport report;
  auto skip = [&report](const std::string& message) {
    report.errors.push_back(absl::InvalidArgumentError(message));
    ++report.skipped;
  };

  PairMap pairs;
  for (size_t i = 0; i < input.pairwise.size(); ++i) {
    const priors::PairwisePriors& raw = input.pairwise[i];
    const std::string file = FileOf(input.pairwise_files, i, raw.dominant + ".json");
    if (catalog.Find(raw.dominant) == nullptr) {
      skip(absl::StrCat("file '", file, "': dominant '", raw.dominant,
                        "': not in the model catalog"));
      continue;
    }
    if (catalog.Find(raw.secondary) == nullptr) {
      skip(
          absl::StrCat("file '", file, "': entry '", raw.secondary, "': not in the model catalog"));
      continue;
    }
    auto [it, inserted] = pairs.try_emplace({raw.dominant, raw.secondary});
    if (!inserted) {
      skip(absl::StrCat("file '", file, "': entry '", raw.secondary, "': duplicate pair"));
      continue;
    }
    ImportedPair& pair = it->second;
    pair.pairwise.dominant = raw.dominant;
    pair.pairwise.secondary = raw.secondary;
    pair.pairwise.samples_removed = raw.samples_removed;
    pair.remap.assign(raw.poses.size(), kRemoved);
    std::vector<uint8_t> noise(raw.poses.size(), 0);
    if (options.denoise) {
      priors::DpcOptions dpc = options.dpc;
      dpc.seed = PairSeed(options.seed, raw.dominant, raw.secondary);
      noise = priors::RunDpc(raw.poses, dpc).noise;
    }
    for (size_t k = 0; k < raw.poses.size(); ++k) {
      if (noise[k]) {
        ++pair.pairwise.samples_removed;
        ++report.samples_removed;
        continue;
      }
      pair.remap[k] = static_cast<int32_t>(pair.pairwise.poses.size());
      pair.pairwise.poses.push_back(raw.poses[k]);
    }
    pair.pairwise.samples_kept = static_cast<uint32_t>(pair.pairwise.poses.size());
    report.samples += raw.poses.size();
    report.samples_kept += pair.pairwise.poses.size();
  }

  HL_ASSIGN_OR_RETURN(const uint64_t version, store.AllocateVersion());
  internal::BatchWriter writer(store, version, kBatchEntries, kBatchPoses);
  for (const auto& id : catalog.SortedIds()) {
    writer.batch().models.push_back(*catalog.Find(id));
    ++report.models;
    HL_RETURN_IF_ERROR(writer.Added(0));
  }

  for (size_t i = 0; i < input.chains.size(); ++i) {
    const priors::PatternChains& raw = input.chains[i];
    const std::string file =
        FileOf(input.chains_files, i, raw.dominant + "-" + raw.secondary + ".json");
    const std::string* unknown = catalog.Find(raw.dominant) == nullptr    ? &raw.dominant
                                 : catalog.Find(raw.secondary) == nullptr ? &raw.secondary
                                                                          : nullptr;
    if (unknown != nullptr) {
      skip(absl::StrCat("file '", file, "': model '", *unknown, "': unknown model id"));
      continue;
    }
    {
      auto it = pairs.find({raw.dominant, raw.secondary});
      if (it == pairs.end()) {
        skip(absl::StrCat("file '", file, "': no pairwise priors for '", raw.dominant, "' -> '",
                          raw.secondary, "'"));
        continue;
      }
      ImportedPair& pair = it->second;
      priors::PatternChains chains{raw.dominant, raw.secondary, {}, {}};
      std::optional<std::string> bad;
      for (size_t c = 0; c < raw.chains.size() && !bad; ++c) {
        std::vector<uint32_t> kept;
        for (size_t j = 0; j < raw.chains[c].size(); ++j) {
          const uint32_t index = raw.chains[c][j];
          if (index >= pair.remap.size()) {
            bad = absl::StrCat("file '", file, "': chains[", c, "][", j, "]: index ", index,
                               " out of range (", pair.remap.size(), " samples)");
            break;
          }
          if (pair.remap[index] != kRemoved)
            kept.push_back(static_cast<uint32_t>(pair.remap[index]));
        }
        if (!kept.empty()) chains.chains.push_back(std::move(kept));
      }
      if (bad) {
        skip(*bad);
        continue;
      }
      pair.has_chains = true;
      ++report.chains_imported;
      writer.batch().chains.push_back(std::move(chains));
      HL_RETURN_IF_ERROR(writer.Added(0));
    }
  }

  for (auto& [key, pair] : pairs) {
    if (options.build_missing_chains && !pair.has_chains && !pair.pairwise.poses.empty()) {
      writer.batch().chains.push_back(priors::BuildPatternChains(
          pair.pairwise, *catalog.Find(key.second), options.chain,
          base::HashCombine(PairSeed(options.seed, key.first, key.second), 1)));
      ++report.chains_built;
      HL_RETURN_IF_ERROR(writer.Added(0));
    }
    ++report.pairwise;
    writer.batch().pairwise.push_back(std::move(pair.pairwise));
    HL_RETURN_IF_ERROR(writer.Added(writer.batch().pairwise.back().poses.size()));
  }

  for (size_t i = 0; i < input.hyper.size(); ++i) {
    const priors::HyperRelation& raw = input.hyper[i];
    std::string members_name;
    for (size_t m = 0; m < raw.key.secondaries.size(); ++m) {
      if (m > 0 && raw.key.secondaries[m] == raw.key.secondaries[m - 1]) continue;
      absl::StrAppend(&members_name, members_name.empty() ? "" : "_", raw.key.secondaries[m]);
    }
    const std::string file = FileOf(
        input.hyper_files, i, absl::StrCat("hyper/", raw.key.dominant, "-", members_name, ".json"));
    std::optional<std::string> bad;
    std::vector<const ImportedPair*> members;
    if (catalog.Find(raw.key.dominant) == nullptr) {
      bad = absl::StrCat("file '", file, "': model '", raw.key.dominant, "': unknown model id");
    }
    for (size_t m = 0; m < raw.key.secondaries.size() && !bad; ++m) {
      const std::string& id = raw.key.secondaries[m];
      auto it = pairs.find({raw.key.dominant, id});
      if (catalog.Find(id) == nullptr) {
        bad = absl::StrCat("file '", file, "': entry '", id, "': unknown model id");
      } else if (it == pairs.end()) {
        bad = absl::StrCat("file '", file, "': entry '", id, "': no pairwise priors with '",
                           raw.key.dominant, "'");
      } else {
        members.push_back(&it->second);
      }
    }
    priors::HyperRelation relation{raw.key, version, {}};
    for (size_t p = 0; p < raw.priors.size() && !bad; ++p) {
      if (raw.priors[p].size() != members.size()) {
        bad = absl::StrCat("file '", file, "': [", p, "]: ", raw.priors[p].size(), " indices for ",
                           members.size(), " secondaries");
        break;
      }
      std::vector<uint32_t> row;
      for (size_t m = 0; m < members.size(); ++m) {
        const uint32_t index = raw.priors[p][m];
        if (index >= members[m]->remap.size()) {
          bad = absl::StrCat("file '", file, "': [", p, "]: entry '", raw.key.secondaries[m],
                             "': index ", index, " out of range (", members[m]->remap.size(),
                             " samples)");
          break;
        }
        if (members[m]->remap[index] == kRemoved) break;
        row.push_back(static_cast<uint32_t>(members[m]->remap[index]));
      }
      if (row.size() == members.size()) relation.priors.push_back(std::move(row));
    }
    if (bad) {
      skip(*bad);
      continue;
    }
    ++report.hyper;
    writer.batch().hyper.push_back(std::move(relation));
    HL_RETURN_IF_ERROR(writer.Added(0));
  }

  HL_RETURN_IF_ERROR(writer.Flush());
  report.meta = {version, options.learn_params, options.corpus_digest};
  HL_RETURN_IF_ERROR(store.PutMeta(report.meta));
  HL_RETURN_IF_ERROR(store.DropVersionsBelow(version));
  return report;
}

}  // namespace hl::store
