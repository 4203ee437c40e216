#include "tests/cluster/cluster_helpers.h"

#include <fcntl.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "core/base/mutex.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "gtest/gtest.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::cluster_test {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> WithBinary(std::vector<std::string> args) {
  if (args.empty() || args[0].empty() || args[0][0] != '/') args.insert(args.begin(), HL_BINARY);
  return args;
}

process::ChildOptions LogFiles(const std::string& log_prefix) {
  process::ChildOptions options;
  options.stdout_path = log_prefix + ".out";
  options.stderr_path = log_prefix + ".err";
  return options;
}

}  // namespace

Child::Child(std::vector<std::string> args, const std::string& log_prefix)
    : process::ChildProcess(WithBinary(std::move(args)), LogFiles(log_prefix)) {}

std::string Child::Stdout() const { return ReadFile(stdout_path()); }
std::string Child::Stderr() const { return ReadFile(stderr_path()); }

std::string TestDir(const std::string& name) {
  return hl::testing::ScratchDir("hl_cluster_" + name);
}

void MakeCorpusAndStore(int rooms, const std::string& dir, const std::string& store_dir) {
  corpus::CorpusOptions options;
  options.rooms = rooms;
  options.seed = 1;
  const corpus::Corpus corpus = corpus::GenerateCorpus(options);
  ASSERT_TRUE(corpus::WriteCorpus(corpus, dir).ok());
  const priors::LearnedPriors learned = priors::LearnPriors(corpus.rooms, corpus.catalog, {});
  absl::StatusOr<std::unique_ptr<store::PriorStore>> store = store::OpenRocksDbStore(store_dir);
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<store::PublishReport> report =
      store::PublishLearnedPriors(**store, learned, corpus.catalog);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_GT(report->pairwise, 0u);
}

void CopyDir(const std::string& from, const std::string& to) {
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

void CopyRooms(const std::string& corpus_dir, int count, const std::string& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(corpus_dir) / "rooms"))
    files.push_back(e.path());
  std::sort(files.begin(), files.end());
  fs::create_directories(dir);
  for (int i = 0; i < count && i < static_cast<int>(files.size()); ++i) {
    fs::copy_file(files[i], fs::path(dir) / files[i].filename(),
                  fs::copy_options::overwrite_existing);
  }
}

int ReadPortFile(const std::string& path, absl::Duration timeout) {
  return process::WaitForPortFile(path, timeout);
}

std::string HealthCheck(int port, const std::string& service) {
  grpc::GenericStub generic(
      grpc::CreateChannel(absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  // HealthCheckRequest: field 1, the service name (shorter than 128 bytes here).
  std::string encoded;
  if (!service.empty()) {
    encoded = absl::StrCat("\x0a", std::string(1, static_cast<char>(service.size())), service);
  }
  grpc::Slice slice(encoded);
  grpc::ByteBuffer request(&slice, 1), response;
  hl::base::Notification done;
  grpc::Status status;
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status s) {
                      status = std::move(s);
                      done.Notify();
                    });
  done.WaitForNotification();
  if (!status.ok()) return absl::StrCat("code ", status.error_code());
  std::vector<grpc::Slice> slices;
  if (!response.Dump(&slices).ok()) return "unreadable response";
  std::string bytes;
  for (const grpc::Slice& s : slices) {
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  // HealthCheckResponse: field 1, the status (1 SERVING, 2 NOT_SERVING).
  if (bytes == std::string("\x08\x01", 2)) return "SERVING";
  if (bytes == std::string("\x08\x02", 2)) return "NOT_SERVING";
  return "unexpected response";
}

std::string AwaitHealth(int port, const std::string& want, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  std::string seen = HealthCheck(port);
  while (seen != want && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(50));
    seen = HealthCheck(port);
  }
  return seen;
}

std::multimap<std::pair<std::string, int>, ReceivedRoom> ParseReceived(
    const std::string& stdout_text) {
  std::multimap<std::pair<std::string, int>, ReceivedRoom> out;
  for (absl::string_view line : absl::StrSplit(stdout_text, '\n')) {
    std::vector<std::string> f = absl::StrSplit(line, ' ');
    if (f.size() != 5 || f[0] != "room") continue;
    uint64_t seq = 0;
    int index = 0;
    if (!absl::SimpleAtoi(f[1], &seq) || !absl::SimpleAtoi(f[3], &index)) continue;
    out.insert({{f[2], index}, {seq, f[4] == "ok"}});
  }
  return out;
}

bool WaitForResults(const std::string& stdout_path, int rooms, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  while (absl::Now() < deadline) {
    if (static_cast<int>(ParseReceived(ReadFile(stdout_path)).size()) >= rooms) return true;
    absl::SleepFor(absl::Milliseconds(5));
  }
  return false;
}

std::map<std::string, std::string> LayoutsWithoutTiming(const std::string& out_dir) {
  static const std::regex timing(
      "\"(groupingUs|priorFetchUs|samplingUs|arrangingUs|totalUs)\":-?[0-9]+");
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(out_dir) / "layouts", ec)) {
    out[e.path().filename().string()] =
        std::regex_replace(ReadFile(e.path().string()), timing, "\"$1\":0");
  }
  return out;
}

std::string GeneratePythonStubs(const std::string& dir) {
  // The README's way: scripts/python-stubs.sh with Debian's grpc_tools.
  const std::string stubs = dir + "/py";
  Child generate({"/bin/bash", std::string(HL_SOURCE_DIR) + "/scripts/python-stubs.sh", stubs},
                 dir + "/python-stubs");
  const int code = generate.Wait(absl::Seconds(60));
  EXPECT_EQ(code, 0) << generate.Stderr();
  return code == 0 ? stubs : "";
}

std::string DamageLargestFile(const std::string& dir, const std::string& suffix, double share,
                              int bytes) {
  std::string largest;
  uintmax_t size = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0 ||
        entry.file_size() <= size) {
      continue;
    }
    largest = entry.path().string();
    size = entry.file_size();
  }
  if (largest.empty()) return "";
  std::fstream file(largest, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(static_cast<double>(size) * share));
  const std::string junk(static_cast<size_t>(bytes), '\x5a');
  file.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  return largest;
}

grpc::Status SubmitServerSide(hyperlayout::v1::LayoutService::Stub* stub, const std::string& job,
                              const std::string& path, bool resume,
                              hyperlayout::v1::SubmitJobResponse* response) {
  grpc::ClientContext context;
  hyperlayout::v1::SubmitJobResponse ignored;
  auto writer = stub->SubmitJob(&context, response != nullptr ? response : &ignored);
  hyperlayout::v1::SubmitJobRequest options;
  options.mutable_options()->set_job_id(job);
  options.mutable_options()->set_dataset_path(path);
  options.mutable_options()->set_resume(resume);
  writer->Write(options);
  writer->WritesDone();
  return writer->Finish();
}

}  // namespace hl::cluster_test
