#include "core/formats/dataset_reader.h"

#include <algorithm>
#include <system_error>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace hl::formats {

namespace {

namespace fs = std::filesystem;

bool Inside(const fs::path& root, const fs::path& p) {
  auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  return r == root.end();
}

}  // namespace

absl::StatusOr<std::unique_ptr<DatasetReader>> DatasetReader::Open(const std::string& path,
                                                                   base::Env* env) {
  std::unique_ptr<DatasetReader> reader(new DatasetReader());
  reader->env_ = env;
  absl::StatusOr<bool> directory = env->IsDirectory(path);
  if (!directory.ok()) return directory.status();
  if (!*directory && IsSkLinesPath(path)) {
    absl::StatusOr<std::unique_ptr<SkLineReader>> lines =
        SkLineReader::Open(path, DatasetConfinement().max_file_bytes);
    if (!lines.ok()) return lines.status();
    reader->lines_ = *std::move(lines);
    reader->jsonl_name_ = fs::path(path).filename().string();
    return reader;
  }
  absl::StatusOr<std::vector<std::string>> files = base::ListJsonInputs(*env, path);
  if (!files.ok()) return files.status();
  reader->files_ = *std::move(files);
  return reader;
}

absl::StatusOr<std::unique_ptr<DatasetReader>> DatasetReader::OpenConfined(
    const std::string& path, const DatasetConfinement& confinement) {
  if (confinement.root.empty()) {
    return absl::PermissionDeniedError(
        absl::StrCat("dataset_path '", path,
                     "': server-side datasets are off on this coordinator (no --data-root)"));
  }
  std::error_code ec;
  const fs::path root = fs::canonical(confinement.root, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        absl::StrCat("--data-root '", confinement.root, "': ", ec.message()));
  }
  // Relative paths are relative to the root. The same message for a path that does not exist
  // and one outside the root: a client learns nothing about files it may not read.
  auto refused = [&path] {
    return absl::PermissionDeniedError(
        absl::StrCat("dataset_path '", path, "': not a dataset under the data root"));
  };
  const fs::path given(path);
  const fs::path resolved = fs::canonical(given.is_absolute() ? given : root / given, ec);
  if (ec || !Inside(root, resolved)) return refused();
  std::unique_ptr<DatasetReader> reader(new DatasetReader());
  reader->env_ = base::Env::Default();
  reader->confinement_ = confinement;
  reader->root_ = root;
  // A .jsonl dataset is one regular file (its links resolved above); its size is not capped, a
  // line's is (the reader holds one line).
  if (IsSkLinesPath(given.string()) || IsSkLinesPath(resolved.string())) {
    if (!fs::is_regular_file(resolved, ec)) return refused();
    absl::StatusOr<std::unique_ptr<SkLineReader>> lines =
        SkLineReader::Open(resolved.string(), confinement.max_file_bytes);
    if (!lines.ok()) return refused();
    reader->lines_ = *std::move(lines);
    reader->jsonl_name_ = given.filename().string();
    return reader;
  }
  absl::StatusOr<std::vector<std::string>> listed =
      base::ListJsonInputs(*reader->env_, resolved.string(), confinement.max_files);
  if (absl::IsResourceExhausted(listed.status())) {
    return absl::ResourceExhaustedError(
        absl::StrCat("dataset_path '", path, "': more than ", confinement.max_files, " files"));
  }
  if (!listed.ok()) return refused();
  reader->files_ = *std::move(listed);
  return reader;
}

std::optional<DatasetItem> DatasetReader::Next() {
  return lines_ != nullptr ? NextLine() : NextFile();
}

std::optional<DatasetItem> DatasetReader::NextFile() {
  if (next_file_ >= files_.size()) return std::nullopt;
  const fs::path file = files_[next_file_++];
  DatasetItem item{file.filename().string(), absl::UnknownError("unread")};
  if (!confinement_) {
    ++parsed_;
    item.scene = ReadSkFile(file.string(), env_);
    return item;
  }
  // Each file again: a link inside a folder may point out of the root.
  std::error_code ec;
  const fs::path real = fs::canonical(file, ec);
  if (ec || !Inside(root_, real) || !fs::is_regular_file(real, ec)) {
    item.scene = absl::PermissionDeniedError(
        absl::StrCat("file '", item.file, "': not a regular file under the data root"));
    return item;
  }
  const uintmax_t size = fs::file_size(real, ec);
  if (ec || size > confinement_->max_file_bytes) {
    item.scene = absl::ResourceExhaustedError(absl::StrCat("file '", item.file, "': larger than ",
                                                           confinement_->max_file_bytes, " bytes"));
    return item;
  }
  ++parsed_;
  item.scene = ReadSkFile(real.string(), env_);
  return item;
}

std::optional<DatasetItem> DatasetReader::NextLine() {
  std::optional<SkLineDocument> document = NextSkLineDocument(*lines_, jsonl_name_);
  if (!document) {
    if (lines_->status().ok()) return std::nullopt;
    // A read that failed part way: one last item says so (its rooms never come), then the end.
    DatasetItem item{jsonl_name_, lines_->status()};
    lines_.reset();
    return item;
  }
  if (!document->error.ok()) return DatasetItem{document->name, document->error};
  DatasetItem item{document->name, absl::UnknownError("unread")};
  ++parsed_;
  item.scene = ParseSkScene(document->text, item.file);
  return item;
}

}  // namespace hl::formats
