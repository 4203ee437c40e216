#include "coordinator/job_input.h"

#include <algorithm>
#include <utility>

namespace hl::coordinator {

namespace {

class PathInput final : public JobInput {
 public:
  PathInput(std::string path, std::unique_ptr<formats::DatasetReader> first)
      : path_(std::move(path)), reader_(std::move(first)) {}

  absl::Status Rewind() override {
    if (fresh_) {  // the reader Open made has not been read from yet
      fresh_ = false;
      return absl::OkStatus();
    }
    absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
        formats::DatasetReader::Open(path_);
    if (!reader.ok()) return reader.status();
    reader_ = *std::move(reader);
    return absl::OkStatus();
  }

  std::optional<formats::DatasetItem> Next() override {
    fresh_ = false;
    return reader_->Next();
  }

 private:
  const std::string path_;
  std::unique_ptr<formats::DatasetReader> reader_;
  bool fresh_ = true;
};

class MemoryDatasetInput final : public JobInput {
 public:
  explicit MemoryDatasetInput(const Dataset& dataset) : dataset_(dataset) {}

  absl::Status Rewind() override {
    next_ = 0;
    return absl::OkStatus();
  }

  std::optional<formats::DatasetItem> Next() override {
    if (next_ >= dataset_.files.size()) return std::nullopt;
    const size_t f = next_++;
    return formats::DatasetItem{dataset_.files[f], dataset_.scenes[f]};
  }

 private:
  const Dataset& dataset_;
  size_t next_ = 0;
};

}  // namespace

absl::StatusOr<std::unique_ptr<JobInput>> OpenPathInput(const std::string& path) {
  absl::StatusOr<std::unique_ptr<formats::DatasetReader>> reader =
      formats::DatasetReader::Open(path);
  if (!reader.ok()) return reader.status();
  return std::make_unique<PathInput>(path, *std::move(reader));
}

std::unique_ptr<JobInput> MemoryInput(const Dataset& dataset) {
  return std::make_unique<MemoryDatasetInput>(dataset);
}

bool RoomWindow::FitsLocked(int64_t rooms) const { return held_ == 0 || held_ + rooms <= limit_; }

bool RoomWindow::TryAdmit(int64_t rooms) {
  hl::base::MutexLock lock(&mu_);
  if (stopped_ || !FitsLocked(rooms)) return false;
  held_ += rooms;
  max_held_ = std::max(max_held_, held_);
  return true;
}

RoomWindow::Admitted RoomWindow::Admit(int64_t rooms, absl::Duration timeout,
                                       int64_t free_at_least) {
  hl::base::MutexLock lock(&mu_);
  const int64_t wanted = std::max(rooms, free_at_least);
  auto ready = [this, wanted]()
                   ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return stopped_ || FitsLocked(wanted); };
  if (!mu_.AwaitWithTimeout(absl::Condition(&ready), timeout)) return Admitted::kTimedOut;
  if (stopped_) return Admitted::kStopped;
  held_ += rooms;
  max_held_ = std::max(max_held_, held_);
  return Admitted::kYes;
}

void RoomWindow::Release(int64_t rooms) {
  hl::base::MutexLock lock(&mu_);
  held_ -= rooms;
}

void RoomWindow::Stop() {
  hl::base::MutexLock lock(&mu_);
  stopped_ = true;
}

int64_t RoomWindow::held() const {
  hl::base::MutexLock lock(&mu_);
  return held_;
}

int64_t RoomWindow::max_held() const {
  hl::base::MutexLock lock(&mu_);
  return max_held_;
}

}  // namespace hl::coordinator
