#include "core/formats/sk_lines.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"

namespace hl::formats {

namespace {

absl::Status FileStatus(absl::string_view verb, const std::string& path) {
  const int error = errno;
  const absl::StatusCode code = error == ENOENT   ? absl::StatusCode::kNotFound
                                : error == EACCES ? absl::StatusCode::kPermissionDenied
                                                  : absl::StatusCode::kUnavailable;
  return absl::Status(code, absl::StrCat("cannot ", verb, " '", path,
                                         "': ", std::strerror(error != 0 ? error : EIO)));
}

}  // namespace

bool IsSkLinesPath(absl::string_view path) {
  return std::filesystem::path(std::string(path)).extension() == ".jsonl";
}

std::optional<SkLineDocument> NextSkLineDocument(SkLineReader& reader,
                                                 absl::string_view jsonl_name) {
  SkLineDocument document;
  int64_t line = 0;
  absl::Status status;
  if (!reader.Next(&document.text, &line, &status)) return std::nullopt;
  document.name = SkLineName(jsonl_name, line);
  if (!status.ok()) {
    document.error =
        absl::Status(status.code(), absl::StrCat("file '", document.name, "': ", status.message()));
  }
  return document;
}

std::string SkLineName(absl::string_view jsonl_name, int64_t line) {
  return absl::StrCat(jsonl_name, ".line", line, ".json");
}

absl::StatusOr<std::unique_ptr<SkLinesWriter>> SkLinesWriter::Open(const std::string& path) {
  std::unique_ptr<SkLinesWriter> writer(new SkLinesWriter(path));
  errno = 0;
  writer->out_.open(path + ".tmp", std::ios::binary | std::ios::trunc);
  if (!writer->out_) return FileStatus("create", path + ".tmp");
  return writer;
}

absl::Status SkLinesWriter::Add(absl::string_view document) {
  while (absl::ConsumeSuffix(&document, "\n")) {
  }
  ++lines_;
  if (absl::StrContains(document, '\n')) {
    return absl::InvalidArgumentError(absl::StrCat("file '", path_, "': line ", lines_,
                                                   ": the SK document spans more than one line"));
  }
  out_ << document << '\n';
  if (!out_) return FileStatus("write", path_ + ".tmp");
  return absl::OkStatus();
}

absl::Status SkLinesWriter::Close() {
  errno = 0;
  out_.close();
  if (out_.fail()) return FileStatus("write", path_ + ".tmp");
  std::error_code ec;
  std::filesystem::rename(path_ + ".tmp", path_, ec);
  if (ec) {
    return absl::UnavailableError(
        absl::StrCat("cannot rename '", path_, ".tmp' to '", path_, "': ", ec.message()));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<SkLineReader>> SkLineReader::Open(const std::string& path,
                                                                 size_t max_line_bytes) {
  std::unique_ptr<SkLineReader> reader(new SkLineReader(path, max_line_bytes));
  errno = 0;
  reader->in_.open(path, std::ios::binary);
  if (!reader->in_) return FileStatus("open", path);
  return reader;
}

bool SkLineReader::Next(std::string* text, int64_t* line, absl::Status* status) {
  *status = absl::OkStatus();
  std::streambuf* buffer = in_.rdbuf();
  while (true) {
    text->clear();
    bool any = false, too_long = false;
    int c;
    // One character at a time through the stream's own buffer: nothing past this line's end is
    // taken from the file, so lines appended later are still read.
    while ((c = buffer->sbumpc()) != std::char_traits<char>::eof()) {
      any = true;
      if (c == '\n') break;
      if (text->size() < max_line_bytes_) {
        text->push_back(static_cast<char>(c));
      } else {
        too_long = true;
      }
    }
    if (!any) {
      // The stream buffer reports a failed read as the end: the position tells them apart.
      std::error_code ec;
      const std::streamoff at = buffer->pubseekoff(0, std::ios::cur, std::ios::in);
      const uintmax_t size = std::filesystem::file_size(path_, ec);
      if (!ec && at >= 0 && static_cast<uintmax_t>(at) < size) {
        error_ = absl::UnavailableError(
            absl::StrCat("cannot read '", path_, "': the read stopped at byte ", at, " of ", size));
      }
      return false;
    }
    *line = ++line_;
    if (!text->empty() && text->back() == '\r') text->pop_back();
    if (too_long) {
      text->clear();
      *status = absl::ResourceExhaustedError(
          absl::StrCat("line ", line_, ": longer than ", max_line_bytes_, " bytes"));
      return true;
    }
    if (text->find_first_not_of(" \t") == std::string::npos) continue;  // an empty line
    return true;
  }
}

}  // namespace hl::formats
