// File-to-file batch runs: laying out a batch of SK-format rooms and writing the outputs of design
// 6: layouts/, previews/ and stats.json. `hyperlayout layout` runs it in one process; the cluster
// reuses the per-room and per-file pieces so its outputs are byte-identical (timing aside).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/base/env.h"
#include "core/formats/sk_format.h"
#include "core/layout/crowding_stats.h"
#include "core/layout/engine.h"
#include "core/layout/in_process.h"
#include "core/priors/hyper_relation.h"
#include "core/priors/prior_source.h"

namespace hl::pipeline {

// How far a batch is, after each chunk of files.
struct BatchProgress {
  int files = 0;       // input documents in all; 0 when not known (the lines of a .jsonl file)
  int files_done = 0;  // documents read, laid out and written
  int layouts_done = 0;
  int layouts_failed = 0;
};

struct BatchOptions {
  layout::LayoutOptions layout;
  uint64_t seed = 1;           // job seed; room seed = base::SeedFor(seed, room id, layout index)
  int layouts_per_room = 1;    // N >= 1 layouts per room
  int threads = 0;             // TBB threads; 0: all cores
  bool previews = true;        // write previews/*.svg
  priors::HyperOptions hyper;  // generation of missing hyper-relations (HyperMode::kWait)
  // Polled between files: true stops the batch; the files finished so far stay written and are
  // reported (BatchReport::interrupted). May be called from any thread.
  std::function<bool()> cancelled;
  // Called after each chunk of files, on the calling thread.
  std::function<void(const BatchProgress&)> progress;
  base::Env* env = base::Env::Default();  // reads the inputs and writes the outputs; not owned
};

// Output names: layouts/<file name> for one layout per room, else layouts/<stem>_<k>.json;
// previews/ <stem>[_<k>]_<room id>.svg (characters outside [A-Za-z0-9._-] become '_').
std::string LayoutFileName(absl::string_view file_name, int layout_index, int layouts_per_room);
// `raw` as a file name stem: [A-Za-z0-9._-] kept, other bytes '_'; a stem that changed or is
// longer than 200 bytes is cut and gets "-" and the FNV-1a hash of `raw`, so it stays unique.
std::string SafeFileStem(absl::string_view raw);
std::string PreviewFileName(absl::string_view file_name, absl::string_view room_id,
                            int layout_index, int layouts_per_room);
// The 3D view's data beside the preview: scenes/<the preview's stem>.js (render::SceneScript).
std::string SceneFileName(absl::string_view file_name, absl::string_view room_id, int layout_index,
                          int layouts_per_room);

// The preview of one laid-out room: clearances from `options`, labels from the catalog categories.
std::string RenderPreview(const scene::Room& room, const scene::RoomLayout& layout,
                          const priors::PriorSource& source, const layout::LayoutOptions& options);
// The 3D view's data of one laid-out room (render::SceneScript): labels and the input's boxes
// from the catalog, the input object's own box for a model the catalog does not know.
std::string RenderSceneScript(const scene::Room& room, const scene::RoomLayout& layout,
                              const priors::PriorSource& source, absl::string_view file_name,
                              absl::string_view stem);

// Writes `out_dir`/layouts/<LayoutFileName> (formats::WriteSkScene with `layouts`, rooms without a
// layout unchanged; no file when `layouts` is empty: failures go to errors.jsonl) and, when
// `previews`, per layout one SVG in previews/ and the 3D view's data in scenes/. Creates the
// folders.
[[nodiscard]] absl::Status WriteFileOutputs(
    const formats::SkScene& scene, absl::Span<const scene::RoomLayout> layouts, int layout_index,
    int layouts_per_room, const priors::PriorSource& source, const layout::LayoutOptions& options,
    const std::string& out_dir, bool previews, base::Env* env = base::Env::Default());

struct BatchReport {
  std::vector<layout::RoomRecord>
      records;               // file order, room order, layout index; unreadable files too
  int files = 0;             // input documents: all of a folder, the lines read of a .jsonl file
  bool interrupted = false;  // BatchOptions::cancelled stopped it: some files were not laid out
};

// Lays out every room of `input` on `options.threads` TBB threads: a folder's *.json files, the
// non-empty lines of a .jsonl file (formats::SkLineReader; line N is the document
// formats::SkLineName, so its outputs are layouts/rooms.jsonl.lineN.json as a cluster writes
// them), or one SK-format file. Each document's outputs are written as soon as it is laid out
// (reading, laying out and writing overlap on all cores), then `out_dir`/stats.json and
// errors.jsonl for the documents done. Errors: NotFound for a missing input, I/O errors writing
// outputs; bad documents and rooms are records with ok = false, the others go on.
[[nodiscard]] absl::StatusOr<BatchReport> LayoutInputs(const std::string& input,
                                                       const priors::PriorSource& source,
                                                       priors::PriorSink* sink,
                                                       const BatchOptions& options,
                                                       const std::string& out_dir);

// Writes `out_dir`/stats.json (layout::StatsJson) and errors.jsonl (layout::ErrorsJsonl) of
// `records`, each replaced as one step. Creates the folder.
[[nodiscard]] absl::Status WriteRecordFiles(const std::string& out_dir,
                                            absl::Span<const layout::RoomRecord> records,
                                            base::Env* env = base::Env::Default());

}  // namespace hl::pipeline
