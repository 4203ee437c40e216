#include "pipeline/batch.h"

#include <tbb/task_arena.h>

#include <filesystem>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/base/mutex.h"
#include "core/base/parallel.h"
#include "core/base/random.h"
#include "core/base/status_macros.h"
#include "core/formats/sk_lines.h"
#include "core/layout/crowding_stats.h"
#include "core/layout/openings.h"
#include "core/render/scene_script.h"
#include "core/render/svg.h"

namespace hl::pipeline {

using layout::ErrorsJsonl;
using layout::LayoutOptions;
using layout::LayoutRoomInProcess;
using layout::MakeOpeningBlocks;
using layout::OpeningBlock;
using layout::RoomRecord;
using layout::StatsJson;

namespace {

namespace fs = std::filesystem;

std::string Sanitize(absl::string_view s) {
  std::string out(s);
  for (char& c : out) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    if (!keep) c = '_';
  }
  return out;
}

std::string Stem(absl::string_view file_name) {
  const std::string name(file_name);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

std::string LayoutFileName(absl::string_view file_name, int layout_index, int layouts_per_room) {
  if (layouts_per_room <= 1) return std::string(file_name);
  return absl::StrCat(Stem(file_name), "_", layout_index, ".json");
}

std::string PreviewFileName(absl::string_view file_name, absl::string_view room_id,
                            int layout_index, int layouts_per_room) {
  std::string stem = Stem(file_name);
  if (layouts_per_room > 1) absl::StrAppend(&stem, "_", layout_index);
  const std::string raw = absl::StrCat(stem, "_", room_id);
  return SafeFileStem(raw) + ".svg";
}

std::string SceneFileName(absl::string_view file_name, absl::string_view room_id, int layout_index,
                          int layouts_per_room) {
  std::string name = PreviewFileName(file_name, room_id, layout_index, layouts_per_room);
  name.replace(name.size() - 4, 4, ".js");
  return name;
}

std::string SafeFileStem(absl::string_view raw) {
  std::string name = Sanitize(raw);
  // Safe on every file system (a name is at most 255 bytes) and unique: a name that had to
  // change, or is too long, is cut and gets a hash (FNV-1a, stable) of the unchanged one, so that
  // ids differing only in replaced characters keep apart.
  constexpr size_t kMaxStem = 200;
  if (name != raw || name.size() > kMaxStem) {
    uint64_t hash = 14695981039346656037ull;
    for (unsigned char c : raw) hash = (hash ^ c) * 1099511628211ull;
    if (name.size() > kMaxStem) name.resize(kMaxStem);
    name = absl::StrCat(name, "-", absl::Hex(hash, absl::kZeroPad16));
  }
  return name;
}

namespace {

// Object i's catalog category, else its model id.
std::vector<std::string> CategoryLabels(const scene::Room& room,
                                        const priors::PriorSource& source) {
  std::vector<std::string> labels;
  for (const scene::Object& o : room.objects) {
    absl::StatusOr<std::shared_ptr<const scene::Model>> model = source.GetModel(o.model_id);
    const bool named = model.ok() && *model != nullptr && !(*model)->category.empty();
    labels.push_back(named ? (*model)->category : o.model_id);
  }
  return labels;
}

}  // namespace

std::string RenderPreview(const scene::Room& room, const scene::RoomLayout& layout,
                          const priors::PriorSource& source, const LayoutOptions& options) {
  std::vector<render::Clearance> clearances;
  for (const OpeningBlock& b :
       MakeOpeningBlocks(room, options.door_clearance_m, options.window_clearance_m)) {
    clearances.push_back({b.box, b.kind == scene::OpeningKind::kDoor});
  }
  return render::RenderSvg(room, layout, clearances, CategoryLabels(room, source));
}

std::string RenderSceneScript(const scene::Room& room, const scene::RoomLayout& layout,
                              const priors::PriorSource& source, absl::string_view file_name,
                              absl::string_view stem) {
  render::SceneScriptInput input;
  input.stem = std::string(stem);
  input.file = std::string(file_name);
  input.room = &room;
  input.layout = &layout;
  input.labels = CategoryLabels(room, source);
  for (const scene::Object& o : room.objects) {
    absl::StatusOr<std::shared_ptr<const scene::Model>> model = source.GetModel(o.model_id);
    if (model.ok() && *model != nullptr) {
      input.input_boxes.emplace_back((*model)->bbox);
    } else {
      input.input_boxes.push_back(o.local_bbox);
    }
  }
  return render::SceneScript(input);
}

namespace {

absl::Status CreateOutputFolders(const std::string& out_dir, bool previews, base::Env* env) {
  HL_RETURN_IF_ERROR(env->CreateDirectories(out_dir + "/layouts"));
  if (previews) {
    HL_RETURN_IF_ERROR(env->CreateDirectories(out_dir + "/previews"));
    HL_RETURN_IF_ERROR(env->CreateDirectories(out_dir + "/scenes"));
  }
  return absl::OkStatus();
}

// WriteFileOutputs into folders that exist.
absl::Status WriteFileOutputsInFolders(const formats::SkScene& scene,
                                       absl::Span<const scene::RoomLayout> layouts,
                                       int layout_index, int layouts_per_room,
                                       const priors::PriorSource& source,
                                       const LayoutOptions& options, const std::string& out_dir,
                                       bool previews, base::Env* env) {
  // A file none of whose rooms was laid out has no layout file: its failures are in errors.jsonl.
  if (layouts.empty()) return absl::OkStatus();
  HL_ASSIGN_OR_RETURN(std::string json, formats::WriteSkScene(scene, layouts));
  HL_RETURN_IF_ERROR(env->WriteFileAtomically(
      absl::StrCat(out_dir, "/layouts/",
                   LayoutFileName(scene.file_name, layout_index, layouts_per_room)),
      json));
  if (!previews) return absl::OkStatus();
  for (const scene::RoomLayout& layout : layouts) {
    for (const auto& room : scene.rooms) {
      if (!room.ok() || room->room.id != layout.room_id) continue;
      const std::string preview =
          PreviewFileName(scene.file_name, layout.room_id, layout_index, layouts_per_room);
      HL_RETURN_IF_ERROR(
          env->WriteFileAtomically(absl::StrCat(out_dir, "/previews/", preview),
                                   RenderPreview(room->room, layout, source, options)));
      const std::string stem = preview.substr(0, preview.size() - 4);
      HL_RETURN_IF_ERROR(env->WriteFileAtomically(
          absl::StrCat(out_dir, "/scenes/", stem, ".js"),
          RenderSceneScript(room->room, layout, source, scene.file_name, stem)));
    }
  }
  return absl::OkStatus();
}

// A batch's output folders, created by the first file that gets as far as writing (as
// WriteFileOutputs creates them for each file), once: not a stat per file. Thread-safe.
class OutputFolders {
 public:
  OutputFolders(const std::string& out_dir, bool previews, base::Env* env)
      : out_dir_(out_dir), previews_(previews), env_(env) {}

  // The first call's result, whichever thread asks.
  absl::Status Create() {
    base::MutexLock lock(&mu_);
    if (!created_) {
      status_ = CreateOutputFolders(out_dir_, previews_, env_);
      created_ = true;
    }
    return status_;
  }

 private:
  const std::string& out_dir_;
  const bool previews_;
  base::Env* const env_;
  base::Mutex mu_;
  bool created_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status status_ ABSL_GUARDED_BY(mu_);
};

}  // namespace

absl::Status WriteFileOutputs(const formats::SkScene& scene,
                              absl::Span<const scene::RoomLayout> layouts, int layout_index,
                              int layouts_per_room, const priors::PriorSource& source,
                              const LayoutOptions& options, const std::string& out_dir,
                              bool previews, base::Env* env) {
  HL_RETURN_IF_ERROR(CreateOutputFolders(out_dir, previews, env));
  return WriteFileOutputsInFolders(scene, layouts, layout_index, layouts_per_room, source, options,
                                   out_dir, previews, env);
}

namespace {

// One input document of a batch: a file, read when it is laid out, or a line of a JSON-lines
// file, read in order beforehand.
struct BatchInput {
  std::string name;    // the file's name, or formats::SkLineName of the line
  std::string path;    // a file: read when laid out; empty for a line
  std::string text;    // a line: its text
  absl::Status error;  // a line that could not be read (too long): the document's record
};

// The documents of `input` in order, one at a time: a folder's *.json files by name, the
// non-empty lines of a .jsonl file, or the one file. Confined to one thread.
class BatchInputs {
 public:
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<BatchInputs>> Open(const std::string& input,
                                                                         base::Env& env) {
    auto inputs = std::unique_ptr<BatchInputs>(new BatchInputs());
    absl::StatusOr<bool> directory = env.IsDirectory(input);
    if (!directory.ok()) return directory.status();
    if (!*directory && formats::IsSkLinesPath(input)) {
      HL_ASSIGN_OR_RETURN(inputs->lines_,
                          formats::SkLineReader::Open(input, formats::kMaxSkLineBytes));
      inputs->jsonl_name_ = fs::path(input).filename().string();
      return inputs;
    }
    HL_ASSIGN_OR_RETURN(inputs->paths_, base::ListJsonInputs(env, input));
    return inputs;
  }

  // Documents in all, when known beforehand (files); 0 for the lines of a .jsonl file.
  int known_total() const { return lines_ == nullptr ? static_cast<int>(paths_.size()) : 0; }
  // Why the documents ended early: a .jsonl file whose read failed part way.
  const absl::Status& read_error() const { return read_error_; }

  // The next document; nullopt after the last (or a read error: read_error()).
  std::optional<BatchInput> Next() {
    if (lines_ == nullptr) {
      if (next_path_ >= paths_.size()) return std::nullopt;
      const std::string& path = paths_[next_path_++];
      return BatchInput{fs::path(path).filename().string(), path, "", absl::OkStatus()};
    }
    std::optional<formats::SkLineDocument> document =
        formats::NextSkLineDocument(*lines_, jsonl_name_);
    if (!document) {
      read_error_ = lines_->status();
      return std::nullopt;
    }
    return BatchInput{std::move(document->name), "", std::move(document->text),
                      std::move(document->error)};
  }

 private:
  BatchInputs() = default;
  std::vector<std::string> paths_;
  size_t next_path_ = 0;
  std::unique_ptr<formats::SkLineReader> lines_;
  std::string jsonl_name_;
  absl::Status read_error_;
};

// One input document laid out and its outputs written: its records (room order, then layout
// index), or a fatal error (outputs that cannot be written for want of space or rights).
struct FileResult {
  bool done = false;
  std::vector<RoomRecord> records;
  absl::Status fatal;
};

FileResult LayOutFile(const BatchInput& input, const priors::PriorSource& source,
                      priors::PriorSink* sink, const BatchOptions& options,
                      const std::string& out_dir, OutputFolders& folders) {
  FileResult result;
  result.done = true;
  const int per_room = std::max(1, options.layouts_per_room);
  const std::string& file = input.name;
  // Only written back: parsed once, no source text kept.
  const formats::SkReadOptions read_options{.source_json = false, .keep_document = true};
  absl::StatusOr<formats::SkScene> scene_or =
      !input.error.ok()    ? absl::StatusOr<formats::SkScene>(input.error)
      : input.path.empty() ? formats::ParseSkScene(input.text, file, read_options)
                           : formats::ReadSkFile(input.path, options.env, read_options);
  if (!scene_or.ok()) {
    result.records.push_back({file, "", 0, false, std::string(scene_or.status().message()), 0, {}});
    return result;
  }
  const formats::SkScene& scene = *scene_or;
  if (scene.rooms.empty()) {
    result.records.push_back(
        {file, "", 0, false, absl::StrFormat("file '%s': rooms: empty room list", file), 0, {}});
  }
  // One task per (room, layout index); a house of many rooms spreads over the cores too.
  const size_t tasks = scene.rooms.size() * static_cast<size_t>(per_room);
  std::vector<absl::StatusOr<scene::RoomLayout>> results(tasks, absl::UnknownError("not run"));
  auto run = [&](size_t t) {
    const auto& room_or = scene.rooms[t / per_room];
    const int index = static_cast<int>(t % per_room);
    if (!room_or.ok()) {
      results[t] = room_or.status();
      return;
    }
    const scene::Room& room = room_or->room;
    results[t] = LayoutRoomInProcess(room, source, sink, options.layout, options.hyper,
                                     base::SeedFor(options.seed, room.id, index));
    if (results[t].ok()) results[t]->layout_index = index;
  };
  if (tasks > 1) {
    base::ParallelFor(size_t{0}, tasks, run);
  } else if (tasks == 1) {
    run(0);
  }
  std::vector<std::vector<scene::RoomLayout>> by_index(per_room);
  for (size_t t = 0; t < tasks; ++t) {
    const auto& room_or = scene.rooms[t / per_room];
    RoomRecord record;
    record.file = file;
    record.layout_index = static_cast<int>(t % per_room);
    if (room_or.ok()) {
      record.room_id = room_or->room.id;
      record.objects = static_cast<int>(room_or->room.objects.size());
    }
    if (results[t].ok()) {
      record.ok = true;
      record.stats = results[t]->stats;
      by_index[record.layout_index].push_back(*std::move(results[t]));
    } else {
      // Every error names its room (the stderr lines as much as errors.jsonl).
      const std::string prefix = absl::StrCat("room '", record.room_id, "': ");
      const absl::string_view message = results[t].status().message();
      record.error = record.room_id.empty() || absl::StartsWith(message, prefix)
                         ? std::string(message)
                         : absl::StrCat(prefix, message);
    }
    result.records.push_back(std::move(record));
  }
  if (absl::Status created = folders.Create(); !created.ok()) {
    result.fatal = created;
    return result;
  }
  for (int k = 0; k < per_room; ++k) {
    const absl::Status written =
        WriteFileOutputsInFolders(scene, by_index[k], k, per_room, source, options.layout, out_dir,
                                  options.previews, base::Env::Default());
    if (written.code() == absl::StatusCode::kInvalidArgument) {
      // The document cannot be written back (e.g. a NaN it was read with): a per-file result.
      result.records.push_back({file, "", k, false, std::string(written.message()), 0, {}});
    } else if (!written.ok()) {
      result.fatal = written;
      return result;
    }
  }
  return result;
}

}  // namespace

absl::StatusOr<BatchReport> LayoutInputs(const std::string& input,
                                         const priors::PriorSource& source, priors::PriorSink* sink,
                                         const BatchOptions& options, const std::string& out_dir) {
  HL_ASSIGN_OR_RETURN(std::unique_ptr<BatchInputs> inputs, BatchInputs::Open(input, *options.env));
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  BatchReport report;
  auto cancelled = [&] { return options.cancelled && options.cancelled(); };
  // Documents go in chunks: each chunk's documents are read, laid out and written on all cores,
  // each as it finishes, while one more task reads the next chunk's lines; between chunks the
  // records are gathered in input order and progress reported. Memory holds two chunks.
  constexpr size_t kChunk = 256;
  auto next_chunk = [&inputs] {
    std::vector<BatchInput> chunk;
    while (chunk.size() < kChunk) {
      std::optional<BatchInput> in = inputs->Next();
      if (!in) break;
      chunk.push_back(*std::move(in));
    }
    return chunk;
  };
  BatchProgress progress;
  progress.files = inputs->known_total();
  OutputFolders folders(out_dir, options.previews, base::Env::Default());
  std::vector<BatchInput> chunk = next_chunk();
  while (!chunk.empty()) {
    if (cancelled()) {
      report.interrupted = true;
      break;
    }
    report.files += static_cast<int>(chunk.size());
    std::vector<FileResult> results(chunk.size());
    std::vector<BatchInput> next;
    arena.execute([&] {
      // Index chunk.size() reads the next chunk.
      hl::base::ParallelFor(size_t{0}, chunk.size() + 1, [&](size_t i) {
        if (i == chunk.size()) {
          next = next_chunk();
        } else if (!cancelled()) {
          results[i] = LayOutFile(chunk[i], source, sink, options, out_dir, folders);
        }
      });
    });
    for (FileResult& r : results) {
      if (!r.done) {
        report.interrupted = true;
        continue;
      }
      if (!r.fatal.ok()) return r.fatal;
      ++progress.files_done;
      for (RoomRecord& record : r.records) {
        ++progress.layouts_done;
        progress.layouts_failed += record.ok ? 0 : 1;
        report.records.push_back(std::move(record));
      }
    }
    if (options.progress) options.progress(progress);
    chunk = std::move(next);
  }
  // A .jsonl file whose read failed part way is an I/O error, not a shorter batch.
  HL_RETURN_IF_ERROR(inputs->read_error());
  if (progress.files > 0) report.files = progress.files;
  HL_RETURN_IF_ERROR(WriteRecordFiles(out_dir, report.records, options.env));
  return report;
}

absl::Status WriteRecordFiles(const std::string& out_dir, absl::Span<const RoomRecord> records,
                              base::Env* env) {
  HL_RETURN_IF_ERROR(env->CreateDirectories(out_dir));
  HL_RETURN_IF_ERROR(env->WriteFileAtomically(out_dir + "/stats.json", StatsJson(records)));
  return env->WriteFileAtomically(out_dir + "/errors.jsonl", ErrorsJsonl(records));
}

}  // namespace hl::pipeline
