// Helpers of the cluster tests: `hyperlayout` child processes on loopback ports chosen by the OS,
// a learnt prior store per test, and reading what a client received.
#pragma once

#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/time/time.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "process/child_process.h"
#include "tests/testing/test_data.h"

namespace hl::cluster_test {

// A child process running HL_BINARY with `args` (or args[0] itself when it is an absolute path),
// stdout and stderr to `log_prefix`.out and .err. Killed (SIGKILL) and reaped on destruction if
// still running.
class Child : public process::ChildProcess {
 public:
  Child(std::vector<std::string> args, const std::string& log_prefix);

  bool running() { return Running(); }
  std::string Stdout() const;
  std::string Stderr() const;
};

// A fresh directory for one test (removed first when present), removed when the test passes
// (testing::ScratchDir).
std::string TestDir(const std::string& name);

// Writes a corpus of `rooms` rooms (seed 1) to `dir` (models.json, rooms/*.json) and learns its
// priors into a RocksDB store at `store_dir`, in this process.
void MakeCorpusAndStore(int rooms, const std::string& dir, const std::string& store_dir);

// Copies directory `from` to `to` (recursively).
void CopyDir(const std::string& from, const std::string& to);

// Copies the first `count` room files of `corpus_dir`/rooms into `dir` (sorted by name).
void CopyRooms(const std::string& corpus_dir, int count, const std::string& dir);

// Polls `path` until it holds a port number; 0 after `timeout`.
int ReadPortFile(const std::string& path, absl::Duration timeout = absl::Seconds(20));

// grpc.health.v1.Health/Check of `service` over plaintext to 127.0.0.1:`port` (a --health-listen
// port): "SERVING", "NOT_SERVING", or "code N" with the call's error code (5: NOT_FOUND).
std::string HealthCheck(int port, const std::string& service = "");
// Polls HealthCheck(port) until it answers `want`; returns the last answer.
std::string AwaitHealth(int port, const std::string& want,
                        absl::Duration timeout = absl::Seconds(20));

// Lines "room <seq> <room id> <layout index> ok|error" a `submit --print-events` printed:
// (room id, layout index) -> sequence numbers (more than one: a duplicate).
struct ReceivedRoom {
  uint64_t sequence;
  bool ok;
};
std::multimap<std::pair<std::string, int>, ReceivedRoom> ParseReceived(
    const std::string& stdout_text);

// Polls until `stdout_path` has at least `rooms` result lines; false on timeout.
bool WaitForResults(const std::string& stdout_path, int rooms,
                    absl::Duration timeout = absl::Seconds(30));

// The files of `dir`/layouts with the layout stats' timing fields removed: name -> content.
std::map<std::string, std::string> LayoutsWithoutTiming(const std::string& out_dir);

using ::hl::testing::ReadFile;

// Damages a RocksDB directory on disk: overwrites `bytes` bytes at `share` of the length of its
// largest file ending in `suffix` (".sst" a table, ".log" the write-ahead log). Returns that
// file's path, "" when there is none.
std::string DamageLargestFile(const std::string& dir, const std::string& suffix, double share,
                              int bytes = 256);

// Generates the Python stubs of the client API (scene.proto, cluster.proto) into `dir`/py with
// Debian's grpc_tools and returns that folder; "" (and a test failure) when protoc fails.
// Debian's grpc_tools bundles a protoc older than proto3 `optional`; the label only changes the
// generated API (explicit presence), not the wire format, so the stubs are generated from copies
// of the protos without it.
std::string GeneratePythonStubs(const std::string& dir);

// Submits job `job` (job_id) whose rooms the coordinator reads from `path`
// (JobOptions.dataset_path), or with `resume` the rest of its cut submission, and returns the
// call's status (its response in `*response` when given).
grpc::Status SubmitServerSide(hyperlayout::v1::LayoutService::Stub* stub, const std::string& job,
                              const std::string& path, bool resume = false,
                              hyperlayout::v1::SubmitJobResponse* response = nullptr);

}  // namespace hl::cluster_test
