// Child processes of the project's own binary, as `bench` and the cluster tests start them: a
// coordinator, workers or a store on loopback ports that they announce in a port file, and what
// those processes use (resident set, state on disk).
#pragma once

#include <sys/types.h>

#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/time/time.h"

namespace hl::process {

struct ChildOptions {
  // Where the child's stdout and stderr go (created or truncated). Both may name one file; an
  // empty stderr_path sends stderr to stdout_path, an empty stdout_path to /dev/null.
  std::string stdout_path;
  std::string stderr_path;
  // How the destructor stops a child still running: this signal, then SIGKILL once `stop_grace`
  // has passed.
  int stop_signal = SIGKILL;
  absl::Duration stop_grace = absl::Seconds(10);
};

// A running child process: `argv[0]` is the program (an absolute path), the rest its arguments.
// Stopped (ChildOptions::stop_signal) and reaped on destruction if still running. Confined to the
// thread that uses it.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> argv, ChildOptions options);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // -1 when the fork failed.
  pid_t pid() const { return pid_; }
  void Signal(int signal);
  // Whether the child still runs (reaps it when it has exited).
  bool Running();
  // Waits for the exit: the exit code, 128 + the signal when a signal ended it, -1 on timeout.
  int Wait(absl::Duration timeout = absl::Seconds(30));

  const std::string& stdout_path() const { return options_.stdout_path; }
  const std::string& stderr_path() const { return options_.stderr_path; }

 private:
  ChildOptions options_;
  pid_t pid_ = -1;
  int status_ = -1;
  bool reaped_ = false;
};

// The path of the running binary (/proc/self/exe), or "hyperlayout" when it cannot be read.
std::string SelfExecutable();

// Polls `path` (a server's --port-file) until it holds a port number; 0 after `timeout`.
int WaitForPortFile(const std::string& path, absl::Duration timeout = absl::Seconds(20));

// A process's current resident set (VmRSS) and its peak (VmHWM), in bytes; 0 when unknown.
int64_t ResidentBytes(pid_t pid);
int64_t PeakResidentBytes(pid_t pid);

// The CPU time (user + system) a process has used so far, in seconds; 0 when unknown.
double CpuSeconds(pid_t pid);

// The bytes of the regular files under `dir` (a server's state folder), 0 when it is missing.
int64_t DirectoryBytes(const std::string& dir);

}  // namespace hl::process
