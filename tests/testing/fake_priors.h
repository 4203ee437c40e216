// A prior source the tests fill by hand, so that a layout test states the exact priors it needs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/priors/prior_kinds.h"
#include "core/priors/prior_source.h"
#include "core/scene/scene.h"

namespace hl::testing {

// A PriorSource over one map of entries (kind name, encoded key) filled by the test, read through
// the core's generic accessor path (priors::PriorSourceByKind). Filled before use, then read-only
// (thread-safe reads, except hyper_reads: single-threaded tests only).
class FakePriors : public priors::PriorSourceByKind<FakePriors> {
 public:
  void AddModel(scene::Model model);
  void AddPairwise(const std::string& dominant, const std::string& secondary,
                   std::vector<scene::Transform> poses);
  void AddChains(const std::string& dominant, const std::string& secondary,
                 std::vector<std::vector<uint32_t>> chains);
  void AddHyper(priors::HyperRelation relation);
  void AddWall(const std::string& model, std::vector<priors::WallSample> samples);
  int hyper_reads() const { return hyper_reads_; }

  uint64_t version() const override { return 1; }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override;

  // The entry of `Kind` under `key`; nullptr when the test added none.
  template <priors::EntryKind Kind>
  absl::StatusOr<std::shared_ptr<const typename Kind::Value>> Get(
      const typename Kind::Key& key) const {
    if constexpr (std::is_same_v<Kind, priors::HyperEntry>) ++hyper_reads_;
    auto it = entries_.find({std::string(Kind::kName), Kind::EncodeKey(key)});
    if (it == entries_.end()) return nullptr;
    return std::static_pointer_cast<const typename Kind::Value>(it->second);
  }

 private:
  template <priors::EntryKind Kind>
  void Put(typename Kind::Value value) {
    std::pair<std::string, std::string> key(std::string(Kind::kName),
                                            Kind::EncodeKey(Kind::KeyOf(value)));
    entries_[std::move(key)] = std::make_shared<const typename Kind::Value>(std::move(value));
  }

  std::map<std::pair<std::string, std::string>, std::shared_ptr<const void>> entries_;
  std::map<std::string, std::shared_ptr<std::vector<std::string>>> secondaries_;
  mutable int hyper_reads_ = 0;
};

}  // namespace hl::testing
