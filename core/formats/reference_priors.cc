#include "core/formats/reference_priors.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "core/base/status_macros.h"
#include "core/formats/internal/json.h"

namespace hl::formats {
namespace {

namespace fs = std::filesystem;
using internal::JsonValue;

struct Loaded {
  std::string name;  // as reported: "104.json", "hyper/104-a_b.json"
  std::string stem;
  rapidjson::Document doc;
};

class Importer {
 public:
  explicit Importer(ReferencePriors& out) : out_(out) {}

  void Error(const std::string& file, const std::string& entry, const std::string& what) {
    out_.errors.push_back(absl::InvalidArgumentError(
        entry.empty() ? absl::StrFormat("file '%s': %s", file, what)
                      : absl::StrFormat("file '%s': %s: %s", file, entry, what)));
    ++out_.skipped;
  }

  // Parses a file's text (or reports why it could not be read); reports and returns false when it
  // is not JSON.
  bool Load(const std::string& name, const absl::StatusOr<std::string>& text, Loaded& loaded) {
    loaded.name = name;
    loaded.stem = fs::path(name).stem().string();
    if (!text.ok()) {
      Error(name, "", std::string(text.status().message()));
      return false;
    }
    const absl::Status parsed = internal::ParseJson(*text, "", loaded.doc);
    if (!parsed.ok()) {
      // "<context>: invalid JSON at offset N: <reason>" with an empty context.
      Error(name, "", std::string(absl::StripPrefix(parsed.message(), ": ")));
      return false;
    }
    return true;
  }

  void Pairwise(const Loaded& f) {
    const std::string& dominant = f.stem;
    for (auto it = f.doc.MemberBegin(); it != f.doc.MemberEnd(); ++it) {
      const std::string secondary(it->name.GetString(), it->name.GetStringLength());
      const std::string entry = absl::StrFormat("secondary '%s'", secondary);
      if (!it->value.IsArray()) {
        Error(f.name, entry, "not a list of samples");
        continue;
      }
      priors::PairwisePriors p;
      p.dominant = dominant;
      p.secondary = secondary;
      for (rapidjson::SizeType i = 0; i < it->value.Size(); ++i) {
        const JsonValue& s = it->value[i];
        const std::string sample = absl::StrFormat("%s: sample %d", entry, i);
        if (!s.IsArray() || s.Size() != 4) {
          Error(f.name, sample, "expected [x, y, z, theta]");
          continue;
        }
        double v[4];
        bool ok = true;
        for (rapidjson::SizeType k = 0; k < 4 && ok; ++k) {
          ok = s[k].IsNumber() && std::isfinite(s[k].GetDouble());
          if (ok) v[k] = s[k].GetDouble();
        }
        if (!ok) {
          Error(f.name, sample, "not 4 finite numbers");
          continue;
        }
        p.poses.push_back({v[0], v[1], v[2], geometry::WrapAngle(v[3])});
      }
      if (p.poses.empty()) {
        Error(f.name, entry, "no usable sample");
        continue;
      }
      p.samples_kept = static_cast<uint32_t>(p.poses.size());
      pairs_[{dominant, secondary}] = out_.pairwise.size();
      dominants_.insert(dominant);
      out_.pairwise.push_back(std::move(p));
    }
  }

  const priors::PairwisePriors* Find(const std::string& dominant,
                                     const std::string& secondary) const {
    auto it = pairs_.find({dominant, secondary});
    return it == pairs_.end() ? nullptr : &out_.pairwise[it->second];
  }

  // Index list -> indices, or an error text.
  static std::string ReadIndices(const JsonValue& v, size_t limit, std::vector<uint32_t>& out) {
    if (!v.IsArray()) return "not a list of prior indices";
    for (const JsonValue& i : v.GetArray()) {
      if (!i.IsUint()) return "an index is not a non-negative integer";
      if (i.GetUint() >= limit)
        return absl::StrFormat("index %d out of range (%d priors)", i.GetUint(), limit);
      out.push_back(i.GetUint());
    }
    return "";
  }

  void Chains(const Loaded& f) {
    // Split "<dominant>-<secondary>" at the '-' that names a known pair.
    const priors::PairwisePriors* pair = nullptr;
    for (size_t pos = f.stem.find('-'); pos != std::string::npos && pair == nullptr;
         pos = f.stem.find('-', pos + 1)) {
      pair = Find(f.stem.substr(0, pos), f.stem.substr(pos + 1));
    }
    if (pair == nullptr) {
      Error(f.name, "", "names no dominant-secondary pair with pairwise priors (unknown model id)");
      return;
    }
    priors::PatternChains chains;
    chains.dominant = pair->dominant;
    chains.secondary = pair->secondary;
    for (rapidjson::SizeType i = 0; i < f.doc.Size(); ++i) {
      std::vector<uint32_t> chain;
      const std::string error = ReadIndices(f.doc[i], pair->poses.size(), chain);
      if (!error.empty() || chain.empty()) {
        Error(f.name, absl::StrFormat("chain %d", i), error.empty() ? "empty" : error);
        continue;
      }
      chains.chains.push_back(std::move(chain));
    }
    if (!chains.chains.empty()) out_.chains.push_back(std::move(chains));
  }

  void Hyper(const Loaded& f) {
    std::string dominant;
    for (size_t pos = f.stem.find('-'); pos != std::string::npos; pos = f.stem.find('-', pos + 1)) {
      if (dominants_.contains(f.stem.substr(0, pos))) dominant = f.stem.substr(0, pos);
    }
    if (dominant.empty()) {
      Error(f.name, "", "names no dominant with pairwise priors (unknown model id)");
      return;
    }
    if (!f.doc.IsArray()) {
      Error(f.name, "", "not a list of hyper-priors");
      return;
    }
    priors::HyperRelation relation;
    bool have_key = false;
    for (rapidjson::SizeType i = 0; i < f.doc.Size(); ++i) {
      const JsonValue& e = f.doc[i];
      const std::string entry = absl::StrFormat("hyper-prior %d", i);
      if (!e.IsObject() || e.MemberCount() == 0) {
        Error(f.name, entry, "not a {secondary id: [prior indices]} object");
        continue;
      }
      std::map<std::string, std::vector<uint32_t>> members;  // sorted by id
      std::string error;
      for (auto it = e.MemberBegin(); it != e.MemberEnd() && error.empty(); ++it) {
        const std::string secondary(it->name.GetString(), it->name.GetStringLength());
        const priors::PairwisePriors* pair = Find(dominant, secondary);
        if (pair == nullptr) {
          error = absl::StrFormat("unknown secondary '%s' for dominant '%s'", secondary, dominant);
          break;
        }
        std::vector<uint32_t>& indices = members[secondary];
        error = ReadIndices(it->value, pair->poses.size(), indices);
        if (error.empty() && indices.empty())
          error = absl::StrFormat("no index for '%s'", secondary);
        if (!error.empty()) error = absl::StrFormat("'%s': %s", secondary, error);
      }
      if (!error.empty()) {
        Error(f.name, entry, error);
        continue;
      }
      std::vector<std::string> multiset;
      std::vector<uint32_t> prior;
      for (const auto& [secondary, indices] : members) {
        for (uint32_t index : indices) {
          multiset.push_back(secondary);
          prior.push_back(index);
        }
      }
      priors::HyperKey key = priors::HyperKey::Make(dominant, multiset);
      if (!have_key) {
        relation.key = std::move(key);
        have_key = true;
      } else if (!(key == relation.key)) {
        Error(f.name, entry,
              absl::StrFormat("members %s differ from the file's %s", key.Encode(),
                              relation.key.Encode()));
        continue;
      }
      relation.priors.push_back(std::move(prior));
    }
    if (have_key) out_.hyper.push_back(std::move(relation));
  }

 private:
  ReferencePriors& out_;
  std::map<std::pair<std::string, std::string>, size_t> pairs_;
  std::set<std::string> dominants_;
};

struct Source {
  std::string name;
  absl::StatusOr<std::string> text;
};

ReferencePriors Import(const std::vector<Source>& top, const std::vector<Source>& hyper) {
  ReferencePriors out;
  Importer importer(out);
  std::vector<Loaded> chain_files;
  for (const Source& source : top) {
    Loaded f;
    if (!importer.Load(source.name, source.text, f)) continue;
    if (f.doc.IsObject()) {
      importer.Pairwise(f);
    } else if (f.doc.IsArray()) {
      chain_files.push_back(std::move(f));
    } else {
      importer.Error(f.name, "", "neither pairwise priors (object) nor pattern chains (list)");
    }
  }
  for (const Loaded& f : chain_files) importer.Chains(f);
  for (const Source& source : hyper) {
    Loaded f;
    if (importer.Load(source.name, source.text, f)) importer.Hyper(f);
  }
  auto by_pair = [](const auto& a, const auto& b) {
    return std::tie(a.dominant, a.secondary) < std::tie(b.dominant, b.secondary);
  };
  std::sort(out.pairwise.begin(), out.pairwise.end(), by_pair);
  std::sort(out.chains.begin(), out.chains.end(), by_pair);
  std::sort(out.hyper.begin(), out.hyper.end(),
            [](const auto& a, const auto& b) { return a.key.Encode() < b.key.Encode(); });
  return out;
}

}  // namespace

absl::StatusOr<ReferencePriors> ReadReferencePriors(const std::string& dir, base::Env* env) {
  HL_ASSIGN_OR_RETURN(const std::vector<std::string> top_files, env->ListJsonFiles(dir));
  // The hyper folder is optional.
  absl::StatusOr<std::vector<std::string>> hyper_files = env->ListJsonFiles(dir + "/hyper");
  if (!hyper_files.ok() && !absl::IsNotFound(hyper_files.status())) return hyper_files.status();
  std::vector<Source> top, hyper;
  for (const std::string& path : top_files) {
    top.push_back({internal::Basename(path), env->ReadFile(path)});
  }
  for (const std::string& path : hyper_files.value_or(std::vector<std::string>{})) {
    hyper.push_back({"hyper/" + internal::Basename(path), env->ReadFile(path)});
  }
  return Import(top, hyper);
}

ReferencePriors ParseReferencePriors(absl::Span<const ReferencePriorFile> files) {
  std::vector<Source> top, hyper;
  for (const ReferencePriorFile& file : files) {
    (absl::StartsWith(file.name, "hyper/") ? hyper : top).push_back({file.name, file.text});
  }
  return Import(top, hyper);
}

}  // namespace hl::formats
