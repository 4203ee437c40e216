#include "core/base/env.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace hl::base {
namespace {

absl::StatusCode CodeOf(int error_number) {
  switch (error_number) {
    case ENOENT:
    case ENOTDIR:
      return absl::StatusCode::kNotFound;
    case EACCES:
    case EPERM:
    case EROFS:
      return absl::StatusCode::kPermissionDenied;
    case ENOSPC:
    case EDQUOT:
    case EFBIG:
      return absl::StatusCode::kResourceExhausted;
    case EISDIR:
    case ENOTEMPTY:
    case EEXIST:
      return absl::StatusCode::kFailedPrecondition;
    default:
      return absl::StatusCode::kUnavailable;
  }
}

// Gives unnamed file `fd` (O_TMPFILE) the name `path`: through the descriptor itself where the
// process may (AT_EMPTY_PATH needs CAP_DAC_READ_SEARCH; it saves resolving a /proc path), else
// through /proc/self/fd. 0 or linkat's errno.
int LinkUnnamed(int fd, const std::string& path) {
  if (::linkat(fd, "", AT_FDCWD, path.c_str(), AT_EMPTY_PATH) == 0) return 0;
  if (errno != ENOENT && errno != EPERM) return errno;
  const std::string self = absl::StrCat("/proc/self/fd/", fd);
  return ::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, path.c_str(), AT_SYMLINK_FOLLOW) == 0 ? 0
                                                                                          : errno;
}

// Closes `fd` on every path out of a scope.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }
  // Closes now; returns close's errno, or 0.
  int Close() {
    const int fd = fd_;
    fd_ = -1;
    return ::close(fd) == 0 ? 0 : errno;
  }

 private:
  int fd_;
};

// Writes all of `data` to `fd`; returns write's errno, or 0.
int WriteAll(int fd, absl::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data.remove_prefix(static_cast<size_t>(n));
  }
  return 0;
}

bool IsRegularFile(const std::string& dir, const dirent& entry) {
  if (entry.d_type == DT_REG) return true;
  if (entry.d_type != DT_LNK && entry.d_type != DT_UNKNOWN) return false;
  struct stat st;  // follows a symbolic link to what it names
  return ::stat(absl::StrCat(dir, "/", entry.d_name).c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

class PosixEnv final : public Env {
 public:
  absl::StatusOr<std::string> ReadFile(const std::string& path) override {
    FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) return FileError(errno, "open", path);
    std::string text;
    char buffer[1 << 16];
    while (true) {
      const ssize_t n = ::read(fd.get(), buffer, sizeof(buffer));
      if (n == 0) break;
      if (n < 0) {
        if (errno == EINTR) continue;
        return FileError(errno, "read", path);
      }
      text.append(buffer, static_cast<size_t>(n));
    }
    return text;
  }

  absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents) override {
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    // An unnamed file in the folder (O_TMPFILE) is given its name once it is whole: one directory
    // entry added per file, and nothing left behind by a crash. A file system without unnamed
    // files, or a process without /proc, takes the named temporary file.
    FileDescriptor fd(::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0644));
    if (fd.get() < 0) {
      if (errno == EOPNOTSUPP || errno == EISDIR || errno == EINVAL) {
        return WriteThroughTemporaryName(path, contents);
      }
      return FileError(errno, "write", path);
    }
    if (const int error = WriteAll(fd.get(), contents); error != 0) {
      return FileError(error, "write", path);
    }
    if (const int linked = LinkUnnamed(fd.get(), path); linked != 0) {
      if (linked == ENOENT) return WriteThroughTemporaryName(path, contents);
      if (linked != EEXIST) return FileError(linked, "write", path);
      // Replacing a file: named beside it, then renamed over it.
      const std::string temp = TemporaryName(path);
      if (const int error = LinkUnnamed(fd.get(), temp); error != 0) {
        return FileError(error, "write", path);
      }
      if (::rename(temp.c_str(), path.c_str()) != 0) {
        const int error = errno;
        ::unlink(temp.c_str());
        return FileError(error, "write", path);
      }
    }
    // Local file systems (the ones with unnamed files) report write errors at write, not close.
    if (const int error = fd.Close(); error != 0) return FileError(error, "write", path);
    return absl::OkStatus();
  }

  absl::StatusOr<std::vector<std::string>> ListJsonFiles(const std::string& dir,
                                                         size_t max_files) override {
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) return FileError(errno, "list", dir);
    std::vector<std::string> names;
    errno = 0;
    while (const dirent* entry = ::readdir(d)) {
      if (entry->d_name[0] != '.' && absl::EndsWith(entry->d_name, ".json") &&
          IsRegularFile(dir, *entry)) {
        if (names.size() == max_files) {
          ::closedir(d);
          return absl::ResourceExhaustedError(
              absl::StrCat("cannot list '", dir, "': more than ", max_files, " files"));
        }
        names.emplace_back(entry->d_name);
      }
      errno = 0;
    }
    const int error = errno;
    ::closedir(d);
    if (error != 0) return FileError(error, "list", dir);
    std::sort(names.begin(), names.end());
    const std::string prefix = absl::EndsWith(dir, "/") ? dir : dir + "/";
    for (std::string& name : names) name.insert(0, prefix);
    return names;
  }

  absl::StatusOr<bool> IsDirectory(const std::string& path) override {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) return FileError(errno, "find", path);
    return S_ISDIR(st.st_mode);
  }

  absl::Status CreateDirectories(const std::string& dir) override {
    struct stat st;
    if (dir.empty() || (::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode))) {
      return absl::OkStatus();
    }
    // Each prefix ending before a '/', then the whole path.
    for (size_t end = dir.find('/', 1);; end = dir.find('/', end + 1)) {
      const std::string part = dir.substr(0, end);
      if (::mkdir(part.c_str(), 0755) != 0 && errno != EEXIST)
        return FileError(errno, "create", dir);
      if (end == std::string::npos) break;
    }
    if (::stat(dir.c_str(), &st) != 0) return FileError(errno, "create", dir);
    if (!S_ISDIR(st.st_mode)) return FileError(EEXIST, "create", dir);
    return absl::OkStatus();
  }

  int64_t NowMicros() override {
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

 private:
  // Hidden (ListJsonFiles skips it) and unique among the writers of this process and others.
  std::string TemporaryName(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    return absl::StrCat(dir, ".", name, ".tmp.", ::getpid(), ".", next_temp_.fetch_add(1));
  }

  // WriteFileAtomically through a named temporary file renamed over `path`.
  absl::Status WriteThroughTemporaryName(const std::string& path, absl::string_view contents) {
    const std::string temp = TemporaryName(path);
    FileDescriptor fd(::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0) return FileError(errno, "write", path);
    int error = WriteAll(fd.get(), contents);
    const int closed = fd.Close();
    if (error == 0) error = closed;
    if (error == 0 && ::rename(temp.c_str(), path.c_str()) != 0) error = errno;
    if (error != 0) {
      ::unlink(temp.c_str());
      return FileError(error, "write", path);
    }
    return absl::OkStatus();
  }

  std::atomic<uint64_t> next_temp_{0};
};

}  // namespace

Env* Env::Default() {
  static Env* const env = new PosixEnv();
  return env;
}

absl::StatusOr<std::vector<std::string>> ListJsonInputs(Env& env, const std::string& path,
                                                        size_t max_files) {
  absl::StatusOr<bool> directory = env.IsDirectory(path);
  if (!directory.ok()) return directory.status();
  if (!*directory) return std::vector<std::string>{path};
  return env.ListJsonFiles(path, max_files);
}

absl::Status FileError(int error_number, absl::string_view verb, absl::string_view path) {
  return absl::Status(CodeOf(error_number), absl::StrCat("cannot ", verb, " '", path,
                                                         "': ", std::strerror(error_number)));
}

std::optional<uint64_t> FreeBytes(const std::string& path) {
  struct statvfs fs {};
  if (::statvfs(path.c_str(), &fs) != 0) return std::nullopt;
  return uint64_t{fs.f_bavail} * fs.f_frsize;
}

}  // namespace hl::base
