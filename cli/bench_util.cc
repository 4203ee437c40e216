#include "cli/bench_util.h"

#include <sys/resource.h>

#include <csignal>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/corpus/corpus.h"
#include "core/priors/learn.h"
#include "store/publish.h"
#include "store/rocksdb_store.h"

namespace hl::cli {

double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::unique_ptr<process::ChildProcess> StartSelf(std::vector<std::string> args,
                                                 const std::string& log) {
  args.insert(args.begin(), process::SelfExecutable());
  process::ChildOptions options;
  options.stdout_path = log;
  options.stop_signal = SIGTERM;
  options.stop_grace = absl::Seconds(5);
  return std::make_unique<process::ChildProcess>(std::move(args), std::move(options));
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
