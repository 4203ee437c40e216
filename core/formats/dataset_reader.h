// Reads a dataset of SK-format rooms one document at a time: the files of a folder, the lines of
// a JSON-lines file, or one file. Memory is one document (plus a folder's sorted file names),
// never the dataset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/base/env.h"
#include "core/formats/sk_format.h"
#include "core/formats/sk_lines.h"

namespace hl::formats {

// Where a server-side dataset (JobOptions.dataset_path) may come from.
struct DatasetConfinement {
  std::string root;  // empty: server-side datasets are refused
  // Per file of a folder, or per line of a .jsonl file (the file itself may be larger: it is
  // never held whole, and a line is what is parsed at once). [bytes]
  size_t max_file_bytes = size_t{256} << 20;
  size_t max_files = 100000;  // of a folder
};

// One document of a dataset.
struct DatasetItem {
  // A folder's file name (no folder), or SkLineName of a .jsonl file's line.
  std::string file;
  // The parsed document (a room that cannot be parsed is its error inside), or why the file or
  // line cannot be read; errors name the file (and the line).
  absl::StatusOr<SkScene> scene;
};

// Yields the documents of a dataset in order: a folder's *.json files by name, a .jsonl file's
// non-empty lines, or the one file. Each is read and parsed only when Next asks for it. Confined
// to one thread.
class DatasetReader {
 public:
  // `path` as `hyperlayout layout` reads it: a folder of *.json files, a .jsonl file, or one
  // SK-format file (a .jsonl line at most DatasetConfinement's default max_file_bytes). NotFound
  // when nothing is at `path`. `env` must outlive the reader (it reads the .json files).
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<DatasetReader>> Open(
      const std::string& path, base::Env* env = base::Env::Default());
  // Open for a path a client sent: PermissionDenied unless `path` and every file read, symbolic
  // links and `..` resolved, are under the root (the same message for a path that does not exist
  // and one outside: a client learns nothing of files it may not read); only regular files; file
  // (or line) sizes and the folder's file count capped (ResourceExhausted).
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<DatasetReader>> OpenConfined(
      const std::string& path, const DatasetConfinement& confinement);

  // The next document; nullopt after the last.
  std::optional<DatasetItem> Next();
  // Documents parsed so far.
  int64_t parsed() const { return parsed_; }

 private:
  DatasetReader() = default;
  std::optional<DatasetItem> NextFile();
  std::optional<DatasetItem> NextLine();

  base::Env* env_ = nullptr;
  std::optional<DatasetConfinement> confinement_;
  std::filesystem::path root_;  // canonical, when confined
  std::vector<std::string> files_;
  size_t next_file_ = 0;
  std::unique_ptr<SkLineReader> lines_;  // a .jsonl dataset
  std::string jsonl_name_;
  int64_t parsed_ = 0;
};

}  // namespace hl::formats
