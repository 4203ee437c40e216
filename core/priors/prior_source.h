// Where the layout engine reads priors from. core/ defines the interface; store/ implements it
// (RocksDB, in-memory fake, the worker's cache in front of the store service).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/priors/prior_types.h"

namespace hl::priors {

// Read side of the prior store. Implementations are thread-safe. Absent entries are OK results
// holding nullptr; errors are I/O or corruption. Returned values are immutable and stay valid while
// the caller holds them.
class PriorSource {
 public:
  virtual ~PriorSource() = default;

  // The prior version all reads refer to.
  virtual uint64_t version() const = 0;

  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const = 0;
  // Secondary model ids that have pairwise priors with `dominant`, sorted ascending.
  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const std::vector<std::string>>>
  GetSecondaries(absl::string_view dominant) const = 0;
  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const = 0;
  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const = 0;
  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const HyperRelation>> GetHyper(
      const HyperKey& key) const = 0;
  [[nodiscard]] virtual absl::StatusOr<std::shared_ptr<const WallPriors>> GetWall(
      absl::string_view dominant) const = 0;
};

// A source that reads from `base` (which must outlive it): the base of an overlay that answers
// some reads itself and overrides only those.
class ForwardingPriorSource : public PriorSource {
 public:
  explicit ForwardingPriorSource(const PriorSource& base) : base_(base) {}

  uint64_t version() const override { return base_.version(); }
  absl::StatusOr<std::shared_ptr<const scene::Model>> GetModel(
      absl::string_view model_id) const override {
    return base_.GetModel(model_id);
  }
  absl::StatusOr<std::shared_ptr<const std::vector<std::string>>> GetSecondaries(
      absl::string_view dominant) const override {
    return base_.GetSecondaries(dominant);
  }
  absl::StatusOr<std::shared_ptr<const PairwisePriors>> GetPairwise(
      absl::string_view dominant, absl::string_view secondary) const override {
    return base_.GetPairwise(dominant, secondary);
  }
  absl::StatusOr<std::shared_ptr<const PatternChains>> GetChains(
      absl::string_view dominant, absl::string_view secondary) const override {
    return base_.GetChains(dominant, secondary);
  }
  absl::StatusOr<std::shared_ptr<const HyperRelation>> GetHyper(
      const HyperKey& key) const override {
    return base_.GetHyper(key);
  }
  absl::StatusOr<std::shared_ptr<const WallPriors>> GetWall(
      absl::string_view dominant) const override {
    return base_.GetWall(dominant);
  }

 protected:
  const PriorSource& base() const { return base_; }

 private:
  const PriorSource& base_;
};

// Write side used by learning, import and hyper-relation generation. Thread-safe.
class PriorSink {
 public:
  virtual ~PriorSink() = default;
  [[nodiscard]] virtual absl::Status PutHyper(const HyperRelation& relation) = 0;
};

}  // namespace hl::priors
