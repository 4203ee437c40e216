// The kinds of entries a PriorSource serves, as traits: what a lookup of each kind names (its key
// and the key's encoding), the core value it returns and the name of its table. store/prior_kind.h
// adds to each the record it is kept and sent as; PriorSourceByKind turns one templated
// Get<Kind>(key) into every accessor of PriorSource, so the accessor list is written once.
//
// An entry kind is a struct with
//   using Key = ...;     // what a lookup names; may view into the caller's strings
//   using Value = ...;   // the core type, immutable once stored
//   static constexpr absl::string_view kName;  // table name: never renamed once stored
//   static constexpr bool kByDominant;  // encoded keys start with a dominant id and '\0'
//   static std::string EncodeKey(const Key&);
//   static Key KeyOf(const Value&);
// and optionally
//   static constexpr bool kAbsentMayAppear = true;  // absence is not remembered by caches
#pragma once

#include <concepts>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/priors/prior_source.h"
#include "core/priors/prior_types.h"
#include "core/scene/scene.h"

namespace hl::priors {

template <typename K>
concept EntryKind = requires(const typename K::Key& key, const typename K::Value& value) {
  { K::kName } -> std::convertible_to<absl::string_view>;
  { K::kByDominant } -> std::convertible_to<bool>;
  { K::EncodeKey(key) } -> std::same_as<std::string>;
  { K::KeyOf(value) } -> std::convertible_to<typename K::Key>;
};

// Keyed by one id: the id itself.
struct IdKeyed {
  using Key = absl::string_view;
  static constexpr bool kByDominant = false;
  static std::string EncodeKey(Key id) { return std::string(id); }
};

// The key of the per-pair kinds.
struct PairIds {
  absl::string_view dominant;
  absl::string_view secondary;
};

// Keyed by an ordered pair: dominant '\0' secondary.
struct PairKeyed {
  using Key = PairIds;
  static constexpr bool kByDominant = true;
  static std::string EncodeKey(const PairIds& k) {
    return absl::StrCat(k.dominant, absl::string_view("\0", 1), k.secondary);
  }
};

// The kinds the layout engine reads (design 4). Their names are the column families of stores
// on disk.

struct ModelEntry : IdKeyed {
  using Value = scene::Model;
  static constexpr absl::string_view kName = "models";
  static Key KeyOf(const Value& m) { return m.id; }
};

struct PairwiseEntry : PairKeyed {
  using Value = PairwisePriors;
  static constexpr absl::string_view kName = "pairwise";
  static Key KeyOf(const Value& p) { return {p.dominant, p.secondary}; }
};

struct ChainsEntry : PairKeyed {
  using Value = PatternChains;
  static constexpr absl::string_view kName = "chains";
  static Key KeyOf(const Value& c) { return {c.dominant, c.secondary}; }
};

struct HyperEntry {
  using Key = HyperKey;
  using Value = HyperRelation;
  static constexpr absl::string_view kName = "hyper";
  static constexpr bool kByDominant = true;
  // Hyper-relations appear after their version is published (generation tasks write them).
  static constexpr bool kAbsentMayAppear = true;
  // dominant '\0' the secondaries sorted and joined by '\0' (any order in `key`).
  static std::string EncodeKey(const Key& key);
  static const Key& KeyOf(const Value& h) { return h.key; }
};

struct WallEntry : IdKeyed {
  using Value = WallPriors;
  static constexpr absl::string_view kName = "wall";
  static Key KeyOf(const Value& w) { return w.model; }  // the dominant model
};

// Implements every per-kind accessor of PriorSource once, as Impl::Get<Kind>(key). Impl derives
// from this class and defines
//   template <typename Kind>
//   absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(const typename Kind::Key&)
//       const;
// plus version() and GetSecondaries (not a kind: the list of a dominant's pairwise keys). The kind
// types default to the core's entries; the stores pass their kinds, which add the records.
template <typename Impl, EntryKind Model = ModelEntry, EntryKind Pairwise = PairwiseEntry,
          EntryKind Chains = ChainsEntry, EntryKind Hyper = HyperEntry, EntryKind Wall = WallEntry>
class PriorSourceByKind : public PriorSource {
 public:
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const final {
    return self().template Get<Model>(model_id);
  }
  absl::StatusOr<std::shared_ptr<const PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const final {
    return self().template Get<Pairwise>({dominant, secondary});
  }
  absl::StatusOr<std::shared_ptr<const PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const final {
    return self().template Get<Chains>({dominant, secondary});
  }
  absl::StatusOr<std::shared_ptr<const HyperRelation>> GetHyper(const HyperKey& key) const final {
    return self().template Get<Hyper>(key);
  }
  absl::StatusOr<std::shared_ptr<const WallPriors>> GetWall(
      absl::string_view dominant) const final {
    return self().template Get<Wall>(dominant);
  }

 private:
  const Impl& self() const { return static_cast<const Impl&>(*this); }
};

}  // namespace hl::priors
