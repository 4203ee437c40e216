#include "core/priors/learn.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/priors/dpc.h"
#include "core/priors/pattern_chains.h"
#include "core/priors/relative_poses.h"
#include "core/priors/wall_priors.h"
#include "tbb/blocked_range.h"

namespace hl::priors {
namespace {

constexpr size_t kMaxRoomErrors = 16;

// Seconds since `start_us` on `env`'s clock, and restarts it.
double Lap(base::Env& env, int64_t& start_us) {
  const int64_t now = env.NowMicros();
  const double s = static_cast<double>(now - start_us) * 1e-6;
  start_us = now;
  return s;
}

uint64_t PairSeed(uint64_t seed, const PairwisePriors& pair) {
  return base::HashCombine(seed,
                           base::HashString(absl::StrCat(pair.dominant, "|", pair.secondary)));
}

}  // namespace

LearnedPriors LearnPriors(absl::Span<const scene::Room> rooms, const scene::ModelCatalog& catalog,
                          const LearnOptions& options) {
  LearnedPriors out;
  LearnReport& report = out.report;
  base::Env& env = *options.env;
  const int64_t begin = env.NowMicros();
  int64_t phase = begin;

  std::vector<absl::Status> status(rooms.size());
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, rooms.size(), 32),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            status[i] = scene::ValidateRoom(rooms[i]);
                          }
                        });
  std::vector<const scene::Room*> valid;
  valid.reserve(rooms.size());
  for (size_t i = 0; i < rooms.size(); ++i) {
    if (status[i].ok()) {
      valid.push_back(&rooms[i]);
      continue;
    }
    ++report.rooms_invalid;
    if (report.room_errors.size() < kMaxRoomErrors) {
      report.room_errors.emplace_back(status[i].message());
    }
  }
  report.rooms = rooms.size();
  report.validate_s = Lap(env, phase);

  RelativePoseOptions pose_options;
  pose_options.max_pair_distance_m = options.max_pair_distance_m;
  pose_options.min_support = options.min_support;
  RelativePoseSet raw = ExtractRelativePoses(valid, catalog, pose_options);
  report.objects = raw.stats.objects;
  report.objects_unknown_model = raw.stats.objects_unknown_model;
  report.object_pairs = raw.stats.object_pairs;
  report.model_pairs_seen = raw.stats.model_pairs;
  report.model_pairs_below_support = raw.stats.model_pairs_below_support;
  report.extract_s = Lap(env, phase);

  // Pairs are independent; each one's DPC and chains are deterministic, so the parallel order
  // does not matter. Chunks of one pair: large pairs dominate the cost.
  std::vector<PairwisePriors> denoised(raw.pairs.size());
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, raw.pairs.size(), 1),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            DpcOptions dpc;
                            dpc.w_theta = options.w_theta;
                            dpc.rho_min = options.rho_min;
                            dpc.delta_min = options.delta_min;
                            dpc.min_mean_neighbours = options.min_mean_neighbours;
                            dpc.seed = PairSeed(options.seed, raw.pairs[i]);
                            denoised[i] = DenoisePairwise(raw.pairs[i], dpc);
                          }
                        });
  for (size_t i = 0; i < denoised.size(); ++i) {
    report.samples += raw.pairs[i].poses.size();
    report.samples_removed += denoised[i].samples_removed;
    if (denoised[i].poses.empty()) {
      ++report.model_pairs_all_noise;
      continue;
    }
    report.samples_kept += denoised[i].poses.size();
    out.pairwise.push_back(std::move(denoised[i]));
  }
  raw.pairs = {};
  report.pairs = out.pairwise.size();
  report.denoise_s = Lap(env, phase);

  out.chains.resize(out.pairwise.size());
  ChainOptions chain_options;
  chain_options.chain_gap_m = options.chain_gap_m;
  hl::base::ParallelFor(tbb::blocked_range<size_t>(0, out.pairwise.size(), 1),
                        [&](const tbb::blocked_range<size_t>& r) {
                          for (size_t i = r.begin(); i != r.end(); ++i) {
                            const PairwisePriors& pair = out.pairwise[i];
                            // Present: extraction only pairs objects with catalog models.
                            const scene::Model* secondary = catalog.Find(pair.secondary);
                            out.chains[i] = BuildPatternChains(
                                pair, *secondary, chain_options,
                                base::HashCombine(PairSeed(options.seed, pair), 1));
                          }
                        });
  for (const PatternChains& c : out.chains) report.chains += c.chains.size();
  report.chains_s = Lap(env, phase);

  WallPriorOptions wall_options;
  wall_options.max_wall_samples = options.max_wall_samples;
  wall_options.seed = options.seed;
  out.wall = ExtractWallPriors(valid, catalog, wall_options);
  report.wall_priors = out.wall.size();
  for (const WallPriors& w : out.wall) report.wall_samples += w.samples.size();
  report.wall_s = Lap(env, phase);
  report.total_s = static_cast<double>(env.NowMicros() - begin) * 1e-6;
  return out;
}

}  // namespace hl::priors
