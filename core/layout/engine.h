// The layout engine: the paper's section 5 (design 3.6-3.10) as one function over a room.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/base/env.h"
#include "core/priors/prior_source.h"
#include "core/scene/scene.h"

namespace hl::layout {

// What to do when a group needs a hyper-relation the store does not have (design 3.7).
enum class HyperMode {
  kWait,      // report the missing keys (LayoutOutcome::missing_hyper) and produce no layout
  kFallback,  // sample pairwise priors for that group instead; counted in stats.hyper_fallback
  kOff,       // never use hyper-relations (ablation)
};

struct LayoutOptions {
  HyperMode hyper = HyperMode::kWait;
  double door_clearance_m = -1;  // <0: the door's width. [m]
  // Depth of a window's block for members above its mid-height: the 0.5 m that design 7's
  // win_block metric keeps clear. [m]
  double window_clearance_m = 0.5;
  int max_density_level = 5;   // random poses in free wall spans at 2^n per metre, n = 0..this
  int max_random_poses = 256;  // random poses per placement attempt, at most (bounds failing rooms)
  // Poses tried per room, at most (LayoutStats::poses_tried): the groups and wall objects still
  // to place when it is spent stay unplaced. Real rooms try at most about a hundred (83 on the
  // furnished reference frames, 345 on the default corpus); the bound holds a room of hundreds of
  // objects in a polygon of a thousand short walls (2 million poses, seconds, otherwise) to about
  // 0.1 s of one core, whatever a client submits.
  int max_poses_per_room = 20000;
  double wall_gap_m = 0.0;    // extra gap between a group's back and its wall. [m]
  double group_gap_m = 0.02;  // clearance between groups. [m]
  // Free width a group first tries to keep from the others, so that groups standing side by side
  // or back to front leave a way between them (PhyScene's walkable area grows footprints by 0.15 m:
  // a gap under 0.3 m closes). Where no such pose exists, groups stand group_gap_m apart. 0: off.
  // [m]
  double passage_m = 0.32;
  // Random poses per attempt while keeping that passage (the span ends are always tried).
  int max_passage_random_poses = 32;
  // A group that finds no pose is re-sampled in-group (another hyper-prior, chain or pairwise
  // draw, so another footprint) and tried again up to this many times before it sheds secondaries.
  int max_resamples = 4;
  // Objects group only along relations at least this coherent (PriorCoherence, 0..1): priors
  // learnt from co-occurrence also relate objects that merely share rooms, and grouping those
  // would glue a wardrobe to the bed. 0 groups along every prior.
  double min_coherence = 0.5;
  // The clock of LayoutStats' phase times (never of the layout itself); not owned.
  base::Env* env = base::Env::Default();
};

// The bounds ValidateLayoutOptions holds options to: 2^level poses per metre of wall stay
// countable, and distances are of a room's size.
inline constexpr int kMaxDensityLevel = 16;
inline constexpr double kMaxLayoutDistanceM = 100;  // [m]
inline constexpr int kMaxPosesPerAttempt = 1 << 20;

// InvalidArgument naming the field when `options` are outside those bounds (non-finite or too
// large distances, negative counts, a density level past kMaxDensityLevel). LayoutRoom checks
// them, so options from a peer (a worker's task) cannot make it loop or allocate without bound.
[[nodiscard]] absl::Status ValidateLayoutOptions(const LayoutOptions& options);

struct LayoutOutcome {
  // Valid when missing_hyper is empty (or mode is not kWait).
  scene::RoomLayout layout;
  // Hyper-relation keys this room waits for (HyperMode::kWait only), sorted by Encode().
  std::vector<priors::HyperKey> missing_hyper;
};

// Lays out `room` with priors from `priors`. Deterministic: the same room, priors version, options
// and seed give the same layout bit for bit. Thread-safe (shares only `priors`).
// Errors: InvalidArgument naming the room and field for bad input; store errors pass through.
// A group with no accepted pose is a result (placed = false, counted in stats), not an error.
[[nodiscard]] absl::StatusOr<LayoutOutcome> LayoutRoom(const scene::Room& room,
                                                       const priors::PriorSource& priors,
                                                       const LayoutOptions& options, uint64_t seed);

}  // namespace hl::layout
