// The default synthetic designer corpus (design 8): a fixed catalog of furniture models and a
// deterministic set of furnished rooms, so the main job needs no download.
//
// Rooms are bedrooms, living rooms, dining rooms, studies, kitchens and bathrooms, rectangular or
// L-shaped, with doors and windows. Each room type has a few "style sets" (one fixed model per
// category), so the same (dominant, secondary) model pairs recur across many rooms and the
// learner's per-pair priors get dozens of samples. Furniture stands in coherent groups against
// walls, arranged by designer rules (nightstands flanking the bed, chairs around the table, the TV
// stand facing the sofa across the coffee table, laptop and lamp on the desk, rugs under tables and
// beds, pictures above beds and sofas...). Secondaries get pose noise (sigma 2.5 cm, 2 degrees) and
// about 3 % are outliers (shifted 0.3-0.6 m or turned by 90 degrees) for DPC to remove.
//
// The ground truth is itself plausible, checked with hl::geometry while generating: floor and rug
// footprints inside the room polygon; no same-tier overlap except seats tucked under their
// table/desk; surface objects inside their support's footprint at y = its top; rugs only under
// furniture; door clearances (depth = door width) free; tall furniture away from windows; wall
// objects on free wall spans above lower furniture.
//
// All functions are pure; generation uses hl::base::Rng only and is single-threaded, so the same
// seed gives the same rooms and the same bytes on every machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/base/env.h"
#include "core/formats/sk_lines.h"
#include "core/scene/scene.h"

namespace hl::corpus {

struct CorpusOptions {
  int rooms = 1000;   // rooms to generate (negative counts as 0)
  uint64_t seed = 1;  // the same seed gives the same corpus
};

struct Corpus {
  scene::ModelCatalog catalog;
  std::vector<scene::Room> rooms;  // in room id order
  // ReadCorpus only: per-room and per-model problems (those rooms/models are left out).
  std::vector<absl::Status> errors;
};

// The room types, in the names rooms carry (Room::type).
const std::vector<std::string>& CorpusRoomTypes();

// The corpus catalog (independent of the seed): >= 150 models in >= 25 categories with real-world
// sizes, explicit tiers and dominance.
scene::ModelCatalog CorpusCatalog();

// Generates options.rooms rooms. Room ids are "r<index>-<type>" (index zero-padded to at least 5
// digits), objects "<room id>_<k>", openings "<room id>_door<k>" / "<room id>_window<k>".
Corpus GenerateCorpus(const CorpusOptions& options);

// Writes DIR/models.json (formats::WriteModelCatalog) and DIR/rooms/<room id>.json (one SK-format
// document per room, formats::WriteSkDocument), or with kJsonLines DIR/rooms.jsonl (the same
// documents, one per line, in room order). Creates the folders; removes *.json files in DIR/rooms
// that are not rooms of `corpus` (all of them with kJsonLines) and, with kFiles, DIR/rooms.jsonl,
// so a rewritten corpus is exactly this one. InvalidArgument for two rooms of one id.
[[nodiscard]] absl::Status WriteCorpus(
    const Corpus& corpus, const std::string& dir, base::Env* env = base::Env::Default(),
    formats::SkRoomsFormat format = formats::SkRoomsFormat::kFiles);

// Reads DIR/models.json and DIR/rooms.jsonl (in line order) when it exists, else DIR/rooms/*.json
// (sorted by file name). Errors: NotFound when either is missing, InvalidArgument
// when models.json is not JSON. Bad rooms and models are skipped and listed in Corpus::errors.
[[nodiscard]] absl::StatusOr<Corpus> ReadCorpus(const std::string& dir,
                                                base::Env* env = base::Env::Default());

}  // namespace hl::corpus
