// SK-format JSON lines: one whole SK document (as WriteSkDocument writes it, with its rooms) per
// line, lines independent, empty lines skipped. A dataset of millions of rooms is one file that
// is read a line at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace hl::formats {

// The name that stands for line `line` (1-based) of the JSON-lines file `jsonl_name` (a base name,
// e.g. "rooms.jsonl"): "rooms.jsonl.line7.json". Stable (the line number, not its content), unique
// within the file, a safe file name (results are written as layouts/<name>) that names the line in
// error messages, and the name ParseSkScene gives rooms without an id.
std::string SkLineName(absl::string_view jsonl_name, int64_t line);

// Whether `path` names a JSON-lines file of SK documents (by its extension, ".jsonl").
bool IsSkLinesPath(absl::string_view path);
// The longest line the commands read as one document. [bytes]
inline constexpr size_t kMaxSkLineBytes = size_t{256} << 20;

// How a command writes a dataset's rooms: DIR/rooms/<name>.json, one SK document per file, or
// DIR/rooms.jsonl, one per line (kRoomsJsonLinesFile).
enum class SkRoomsFormat { kFiles, kJsonLines };
inline constexpr char kRoomsJsonLinesFile[] = "rooms.jsonl";

// Writes a JSON-lines file: to `path`.tmp, renamed to `path` by Close, so a reader never sees a
// half-written file. Confined to one thread.
class SkLinesWriter {
 public:
  // NotFound/PermissionDenied/Unavailable naming the file when it cannot be created.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<SkLinesWriter>> Open(const std::string& path);

  // Appends one SK document (its trailing newline, if any, dropped). InvalidArgument when the
  // document holds another newline (it would not be one line).
  [[nodiscard]] absl::Status Add(absl::string_view document);
  // Flushes and renames; the writer takes no more documents.
  [[nodiscard]] absl::Status Close();

 private:
  explicit SkLinesWriter(std::string path) : path_(std::move(path)) {}
  std::string path_;
  std::ofstream out_;
  int64_t lines_ = 0;
};

// Reads a JSON-lines file one line at a time with a buffer of at most `max_line_bytes`: memory is
// one line, never the file. Confined to one thread.
class SkLineReader {
 public:
  // NotFound (or the errno's code) naming the file when it cannot be opened.
  [[nodiscard]] static absl::StatusOr<std::unique_ptr<SkLineReader>> Open(const std::string& path,
                                                                          size_t max_line_bytes);

  // The next non-empty line into *text and its number (1-based) into *line; false at the end of
  // the file (or at a read error). A line longer than max_line_bytes is skipped to its end and
  // returned as a ResourceExhausted *status (*text empty).
  bool Next(std::string* text, int64_t* line, absl::Status* status);
  // Once Next returned false: OK at the end of the file; Unavailable naming the file when the
  // read stopped short of it (an I/O error), so that a cut read is not taken for the whole file.
  [[nodiscard]] absl::Status status() const { return error_; }

 private:
  SkLineReader(std::string path, size_t max_line_bytes)
      : path_(std::move(path)), max_line_bytes_(max_line_bytes) {}
  std::string path_;
  size_t max_line_bytes_;
  std::ifstream in_;
  int64_t line_ = 0;  // lines read so far
  absl::Status error_;
};

// A non-empty line of a JSON-lines file as a document: its name (SkLineName of the file's base
// name `jsonl_name` and the line number) and text, or, for a line longer than the reader takes,
// `error` naming it (ResourceExhausted) and no text.
struct SkLineDocument {
  std::string name;
  std::string text;
  absl::Status error;
};
// The next document of `reader`; nullopt at the end of the file (reader.status() then tells a
// read that stopped short of it).
std::optional<SkLineDocument> NextSkLineDocument(SkLineReader& reader,
                                                 absl::string_view jsonl_name);

}  // namespace hl::formats
