#include "cli/bench_util.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {

namespace fs = std::filesystem;

double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

namespace {

std::string SelfExe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("hyperlayout") : p.string();
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all = {SelfExe()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(all.size() + 1);
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (pid <= 0) return;
  kill(pid, SIGTERM);
  int status = 0;
  for (int i = 0; i < 500; ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return;
    absl::SleepFor(absl::Milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
}

int WaitPort(const std::string& path) {
  for (int i = 0; i < 2000; ++i) {
    std::ifstream in(path);
    int port = 0;
    if (in >> port && port > 0) return port;
    absl::SleepFor(absl::Milliseconds(10));
  }
  return 0;
}

int64_t PeakResidentBytes(pid_t pid) {
  std::ifstream status(absl::StrCat("/proc/", pid, "/status"));
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      int64_t kb = 0;
      status >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

int64_t DirectoryBytes(const std::string& dir) {
  int64_t bytes = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec)) bytes += static_cast<int64_t>(e.file_size(ec));
  }
  return bytes;
}

absl::StatusOr<BenchCorpus> MakeBenchCorpus(const std::string& dir, int rooms) {
  BenchCorpus out;
  out.corpus_dir = dir + "/corpus";
  out.store_dir = dir + "/store";
  corpus::CorpusOptions corpus_options;
  corpus_options.rooms = rooms;
  const corpus::Corpus corpus = corpus::GenerateCorpus(corpus_options);
  if (absl::Status s = corpus::WriteCorpus(corpus, out.corpus_dir); !s.ok()) return s;
  absl::StatusOr<std::unique_ptr<store::PriorStore>> opened =
      store::OpenRocksDbStore(out.store_dir);
  if (!opened.ok()) return opened.status();
  out.store = *std::move(opened);
  const priors::LearnedPriors learned = priors::LearnPriors(corpus.rooms, corpus.catalog, {});
  if (auto r = store::PublishLearnedPriors(*out.store, learned, corpus.catalog); !r.ok()) {
    return r.status();
  }
  absl::StatusOr<coordinator::Dataset> dataset =
      coordinator::ReadDataset(out.corpus_dir + "/rooms");
  if (!dataset.ok()) return dataset.status();
  out.dataset = *std::move(dataset);
  for (const auto& scene : out.dataset.scenes) {
    if (!scene.ok()) continue;
    for (const auto& r : scene->rooms) {
      if (r.ok()) out.rooms.push_back(r->room);
    }
  }
  return out;
}

}  // namespace hl::cli
