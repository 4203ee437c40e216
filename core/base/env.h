// The file system and the clock as the project's code sees them (the shape of leveldb's Env): code
// that reads or writes files, or times itself, is handed an Env instead of calling the operating
// system, so a test can give it a fake one and every failure of one kind comes back with one code.
//
// Error codes, the same from every method (messages name the path and the system's reason):
//   NotFound            the path, or a folder on the way to it, does not exist
//   PermissionDenied    not allowed, or the file system is read-only
//   ResourceExhausted   the disk or the quota is full, or the file would be too large
//   FailedPrecondition  a folder where a file is expected, or a file where a folder is
//   Unavailable         any other failure of the device or the system call (worth trying again)
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace hl::base {

// Implementations are thread-safe.
class Env {
 public:
  virtual ~Env() = default;

  // The operating system's file system and monotonic clock. Never null, never destroyed.
  static Env* Default();

  // The whole content of the file at `path`.
  [[nodiscard]] virtual absl::StatusOr<std::string> ReadFile(const std::string& path) = 0;

  // Replaces the file at `path` with `contents` as one step: they are written to an unnamed file
  // in its folder that is then given the name (where the file system has unnamed files; else to a
  // temporary file beside it), renamed over an existing file. A reader sees the old file or the
  // new one, never part of either; after a failure `path` is as it was and no temporary file is
  // left.
  [[nodiscard]] virtual absl::Status WriteFileAtomically(const std::string& path,
                                                         absl::string_view contents) = 0;

  // The regular files directly in `dir` whose names end in ".json", as `dir`/name, sorted by name
  // (a symbolic link counts as what it names). Names starting with '.' (temporary files of
  // WriteFileAtomically among them) are left out. ResourceExhausted, without reading further,
  // when there are more than `max_files`.
  [[nodiscard]] virtual absl::StatusOr<std::vector<std::string>> ListJsonFiles(
      const std::string& dir, size_t max_files = SIZE_MAX) = 0;

  // Whether `path` is a folder (following symbolic links). NotFound when nothing is there.
  [[nodiscard]] virtual absl::StatusOr<bool> IsDirectory(const std::string& path) = 0;

  // Creates `dir` and any missing parent; OK when it exists already.
  [[nodiscard]] virtual absl::Status CreateDirectories(const std::string& dir) = 0;

  // Microseconds on a monotonic clock with an arbitrary origin: for durations only.
  virtual int64_t NowMicros() = 0;
};

// The inputs of a command that takes a file or a folder: `path` itself when it is not a folder,
// else ListJsonFiles(path, max_files). NotFound when nothing is at `path`.
[[nodiscard]] absl::StatusOr<std::vector<std::string>> ListJsonInputs(Env& env,
                                                                      const std::string& path,
                                                                      size_t max_files = SIZE_MAX);

// The status for a failed file operation, by the table above: "cannot <verb> '<path>': <reason>".
[[nodiscard]] absl::Status FileError(int error_number, absl::string_view verb,
                                     absl::string_view path);

// The bytes an unprivileged process may still write on the file system holding `path`
// (statvfs f_bavail); nullopt when that cannot be told.
std::optional<uint64_t> FreeBytes(const std::string& path);

}  // namespace hl::base
