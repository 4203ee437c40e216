#include "coordinator/job_client.h"

#include <google/protobuf/arena.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "absl/cleanup/cleanup.h"
#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "codec/codec.h"
#include "coordinator/scheduler.h"
#include "core/base/mutex.h"
#include "core/base/status_macros.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "pipeline/batch.h"
#include "store/prior_store.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;
namespace fs = std::filesystem;

namespace {

absl::Status FromGrpc(const grpc::Status& s) {
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()), s.error_message());
}

// The events file of a job: length-delimited JobEvent messages, appended as they arrive.
class EventsFile {
 public:
  static std::string PathFor(const std::string& out_dir, const std::string& job_id) {
    return (fs::path(out_dir) / ".submit" / (pipeline::SafeFileStem(job_id) + ".events")).string();
  }

  static std::vector<v1::JobEvent> Load(const std::string& path) {
    std::vector<v1::JobEvent> events;
    std::ifstream in(path, std::ios::binary);
    if (!in) return events;
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    google::protobuf::io::ArrayInputStream array(data.data(), static_cast<int>(data.size()));
    google::protobuf::io::CodedInputStream coded(&array);
    coded.SetTotalBytesLimit(INT32_MAX);
    while (true) {
      uint32_t size = 0;
      if (!coded.ReadVarint32(&size)) break;
      std::string bytes;
      if (!coded.ReadString(&bytes, static_cast<int>(size))) break;  // a torn last record
      v1::JobEvent event;
      if (!event.ParseFromString(bytes)) break;
      events.push_back(std::move(event));
    }
    return events;
  }

  absl::Status Open(const std::string& path) {
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    out_.open(path, std::ios::binary | std::ios::app);
    if (!out_) return absl::UnavailableError(absl::StrCat("cannot write '", path, "'"));
    return absl::OkStatus();
  }

  void Append(const v1::JobEvent& event) {
    if (!out_) return;
    std::string bytes = event.SerializeAsString();
    std::string header;
    {
      google::protobuf::io::StringOutputStream s(&header);
      google::protobuf::io::CodedOutputStream coded(&s);
      coded.WriteVarint32(static_cast<uint32_t>(bytes.size()));
    }
    out_ << header << bytes;
  }
  // After each message: what was received is on disk before it is acted on further.
  void Flush() {
    if (out_) out_.flush();
  }

 private:
  std::ofstream out_;
};

// The documents of the input in the order the submission reads them, and what is known of each
// (file, layout). A document's scene and its rooms' layouts are held from its registration until
// its files are written (every result of its rooms arrived); after that only its records (every
// (room, layout), as the report lists them) and its place (first submission index, rooms) stay.
// Thread-safe: the submission registers documents while the event loop adds results.
class OutputAssembler {
 public:
  OutputAssembler(int per_room, const priors::PriorSource* source,
                  const layout::LayoutOptions& options, std::string out_dir, bool previews,
                  std::function<void(absl::string_view)> notice, RoomWindow* window)
      : per_room_(per_room),
        options_(options),
        out_dir_(std::move(out_dir)),
        previews_(previews && source != nullptr),
        notice_(std::move(notice)),
        window_(window) {
    static const auto* empty = store::NewMemoryStore().release();
    source_ = source ? source : empty;
  }

  // Documents registered: a pass registers the documents from this one on.
  size_t documents() const {
    hl::base::MutexLock lock(&mu_);
    return documents_.size();
  }
  // Submission indices given so far (the parseable rooms of the registered documents).
  int64_t rooms() const {
    hl::base::MutexLock lock(&mu_);
    return rooms_;
  }
  size_t received() const {
    hl::base::MutexLock lock(&mu_);
    return received_;
  }

  // Takes the next document of the input (`scene`, or why it cannot be read): its parseable rooms
  // get the submission indices from rooms() on and must have been admitted to the window; they
  // are released when its files are written. A document without a parseable room is written at
  // once, as `hyperlayout layout` does; results that arrived before it (a re-attached client) are
  // applied. Errors: I/O errors writing outputs.
  absl::Status Register(const std::string& file, std::shared_ptr<const formats::SkScene> scene,
                        const absl::Status& error) {
    hl::base::MutexLock lock(&mu_);
    firsts_.push_back(static_cast<int>(rooms_));
    Document& d = documents_.emplace_back();
    d.file = file;
    d.first = static_cast<int>(rooms_);
    if (scene == nullptr) {
      d.records.push_back({file, "", 0, false, std::string(error.message()), 0, {}});
      return absl::OkStatus();
    }
    if (scene->rooms.empty()) {
      d.records.push_back(
          {file, "", 0, false, absl::StrFormat("file '%s': rooms: empty room list", file), 0, {}});
    }
    for (const auto& room : scene->rooms) {
      if (room.ok()) d.slots.push_back(static_cast<int>(d.records.size()));
      for (int k = 0; k < per_room_; ++k) {
        layout::RoomRecord& record = d.records.emplace_back();
        record.file = file;
        record.layout_index = k;
        if (!room.ok()) {
          record.error = std::string(room.status().message());
        } else {
          record.room_id = room->room.id;
          record.objects = static_cast<int>(room->room.objects.size());
          record.error = "no result";
        }
      }
    }
    d.rooms = static_cast<int>(d.slots.size());
    rooms_ += d.rooms;
    if (d.rooms == 0) {
      if (out_dir_.empty()) return absl::OkStatus();
      for (int k = 0; k < per_room_; ++k) HL_RETURN_IF_ERROR(WriteFile(d, *scene, k));
      return absl::OkStatus();
    }
    d.received.assign(static_cast<size_t>(d.rooms) * static_cast<size_t>(per_room_), false);
    d.counts.assign(static_cast<size_t>(per_room_), 0);
    d.layouts_left = per_room_;
    if (!out_dir_.empty()) d.scene = std::move(scene);
    // Results that arrived first, in the document's range of indices.
    auto begin = early_.lower_bound({d.first, 0});
    auto end = early_.lower_bound({d.first + d.rooms, 0});
    std::vector<v1::RoomResult> results;
    for (auto it = begin; it != end; ++it) results.push_back(std::move(it->second));
    early_.erase(begin, end);
    for (const v1::RoomResult& result : results) HL_RETURN_IF_ERROR(AddLocked(result));
    if (no_more_results_) Drop(documents_.back());
    return absl::OkStatus();
  }

  // Takes one room result; writes the document's file for that layout once all its rooms have
  // results. A result for a room not registered yet waits for it.
  absl::Status Add(const v1::RoomResult& result) {
    hl::base::MutexLock lock(&mu_);
    return AddLocked(result);
  }

  // No result comes any more (the summary arrived): documents still waiting for one drop what they
  // hold, and so will those registered from now on once they took the results that arrived
  // before them. Rooms without a result keep the record "no result".
  void NoMoreResults() {
    hl::base::MutexLock lock(&mu_);
    no_more_results_ = true;
    for (Document& d : documents_) Drop(d);
  }

  // Every (room, layout) of the registered documents in input order, as pipeline::LayoutInputs
  // lists them.
  std::vector<layout::RoomRecord> Records() const {
    hl::base::MutexLock lock(&mu_);
    std::vector<layout::RoomRecord> records;
    for (const Document& d : documents_) {
      records.insert(records.end(), d.records.begin(), d.records.end());
      std::vector<layout::RoomRecord> errors = d.write_errors;
      std::sort(errors.begin(), errors.end(),
                [](const auto& a, const auto& b) { return a.layout_index < b.layout_index; });
      records.insert(records.end(), errors.begin(), errors.end());
    }
    return records;
  }

 private:
  struct Document {
    std::string file;
    int first = 0;                            // the submission index of its first parseable room
    int rooms = 0;                            // parseable rooms
    std::vector<layout::RoomRecord> records;  // as Records lists them (write errors aside)
    std::vector<int> slots;                   // parseable room -> its first record
    std::vector<bool> received;               // (room j, layout k) at j * per_room + k
    std::vector<layout::RoomRecord> write_errors;  // layouts whose file could not be written back
    // Held until every file of the document is written (the scene only when there is an out_dir).
    int layouts_left = 0;     // layouts whose file is not written yet
    std::vector<int> counts;  // layout -> results received
    std::shared_ptr<const formats::SkScene> scene;
    std::map<std::pair<int, int>, scene::RoomLayout> layouts;  // (room j, layout k) -> layout
  };

  absl::Status AddLocked(const v1::RoomResult& result) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    const int index = result.room_index();
    const int k = result.layout_index();
    if (index < 0 || k < 0 || k >= per_room_) return absl::OkStatus();
    if (index >= rooms_) {
      early_.emplace(std::make_pair(index, k), result);
      return absl::OkStatus();
    }
    // The last document starting at or before `index` (those without a room start where the next
    // one does).
    const size_t f = static_cast<size_t>(std::upper_bound(firsts_.begin(), firsts_.end(), index) -
                                         firsts_.begin() - 1);
    Document& d = documents_[f];
    const int j = index - d.first;
    const size_t at =
        static_cast<size_t>(j) * static_cast<size_t>(per_room_) + static_cast<size_t>(k);
    if (d.received[at]) return absl::OkStatus();
    d.received[at] = true;
    ++received_;
    layout::RoomRecord& record =
        d.records[static_cast<size_t>(d.slots[static_cast<size_t>(j)]) + static_cast<size_t>(k)];
    record = RecordOf(result, record.objects);
    record.file = d.file;
    if (d.layouts_left == 0) return absl::OkStatus();  // dropped: no file is written any more
    if (d.scene != nullptr && !result.has_error()) {
      scene::RoomLayout& layout = d.layouts[{j, k}];
      layout = codec::RoomLayoutFromProto(result.layout());
      layout.layout_index = k;
    }
    if (++d.counts[static_cast<size_t>(k)] < d.rooms) return absl::OkStatus();
    if (d.scene != nullptr) HL_RETURN_IF_ERROR(WriteFile(d, *d.scene, k));
    if (--d.layouts_left == 0) Drop(d);
    return absl::OkStatus();
  }

  // The document holds nothing any more: its rooms leave the window.
  void Drop(Document& d) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (d.rooms == 0 || d.counts.empty()) return;
    d.layouts_left = 0;
    d.scene.reset();
    d.layouts.clear();
    d.counts = {};
    window_->Release(d.rooms);
  }

  absl::Status WriteFile(Document& d, const formats::SkScene& scene, int k)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    std::vector<scene::RoomLayout> layouts;
    for (int j = 0; j < d.rooms; ++j) {
      auto it = d.layouts.find({j, k});
      if (it == d.layouts.end()) continue;  // the room failed
      layouts.push_back(std::move(it->second));
      d.layouts.erase(it);
    }
    absl::Status written = pipeline::WriteFileOutputs(scene, layouts, k, per_room_, *source_,
                                                      options_, out_dir_, previews_);
    if (written.code() == absl::StatusCode::kInvalidArgument) {
      // The document cannot be written back (e.g. two rooms of one id): a per-file result, as
      // `hyperlayout layout` reports it; the other files go on.
      if (notice_) notice_(written.message());
      d.write_errors.push_back({d.file, "", k, false, std::string(written.message()), 0, {}});
      return absl::OkStatus();
    }
    return written;
  }

  const int per_room_;
  const priors::PriorSource* source_ = nullptr;
  const layout::LayoutOptions options_;
  const std::string out_dir_;
  const bool previews_;
  const std::function<void(absl::string_view)> notice_;
  RoomWindow* const window_;
  mutable hl::base::Mutex mu_;
  std::vector<Document> documents_ ABSL_GUARDED_BY(mu_);
  std::vector<int> firsts_ ABSL_GUARDED_BY(mu_);  // document -> its first submission index
  int64_t rooms_ ABSL_GUARDED_BY(mu_) = 0;
  size_t received_ ABSL_GUARDED_BY(mu_) = 0;
  bool no_more_results_ ABSL_GUARDED_BY(mu_) = false;
  // (submission, layout) -> a result for a room not registered yet
  std::map<std::pair<int, int>, v1::RoomResult> early_ ABSL_GUARDED_BY(mu_);
};

// A job id chosen by the client: unique enough that two clients never pick the same one.
std::string NewJobId() {
  std::random_device random;
  const uint64_t bits = (static_cast<uint64_t>(random()) << 32) | random();
  return absl::StrFormat("job-%s-%012x",
                         absl::FormatTime("%Y%m%d-%H%M%S", absl::Now(), absl::UTCTimeZone()),
                         bits & 0xffffffffffffULL);
}

absl::StatusOr<v1::JobStatus> GetJob(v1::LayoutService::Stub& stub, const std::string& job_id) {
  grpc::ClientContext context;
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::JobStatus status;
  grpc::Status s = stub.GetJob(&context, request, &status);
  if (!s.ok()) return FromGrpc(s);
  return status;
}

// Keeps a client going while the coordinator is away (restarting, or refusing work while its
// journal cannot be written): waits with exponential backoff and jitter, for up to `window` since
// the last progress.
class Reconnector {
 public:
  Reconnector(absl::Duration window, std::function<void(absl::string_view)> notice)
      : window_(window), notice_(std::move(notice)) {}

  // True (after a wait) when `s` is worth retrying and the window is not over.
  bool Wait(const absl::Status& s, absl::string_view what) {
    if (!reached_ || (!absl::IsUnavailable(s) && !absl::IsAborted(s))) return false;
    const absl::Time now = absl::Now();
    if (!waiting_) {
      waiting_ = true;
      since_ = now;
    }
    if (now - since_ >= window_) return false;
    std::uniform_real_distribution<double> jitter(0.5, 1.0);
    const absl::Duration delay = std::min(backoff_ * jitter(random_), since_ + window_ - now);
    if (notice_) {
      notice_(absl::StrFormat("%s: %s; trying again in %.1f s", what, s.message(),
                              absl::ToDoubleSeconds(delay)));
    }
    absl::SleepFor(delay);
    backoff_ = std::min(backoff_ * 2, absl::Seconds(5));
    retried_ = true;
    return true;
  }
  // Progress was made: the next fault gets a whole window again.
  void Reset() {
    waiting_ = false;
    backoff_ = absl::Milliseconds(200);
  }
  bool retried() const { return retried_; }
  // The coordinator answered once: from now on, its absence is a fault to wait out (before, it is
  // a wrong address or credentials, reported at once).
  void Reached() { reached_ = true; }

 private:
  const absl::Duration window_;
  const std::function<void(absl::string_view)> notice_;
  bool reached_ = false;
  bool waiting_ = false;
  bool retried_ = false;
  absl::Time since_;
  absl::Duration backoff_ = absl::Milliseconds(200);
  std::minstd_rand random_{std::random_device{}()};
};

constexpr int kSubmitBatchRooms = 64;
constexpr size_t kSubmitBatchBytes = 1 << 20;

// When the job's submission did not finish (a broken stream, a coordinator restart), sends the
// rest through `submit` (the rooms from JobStatus.rooms_received on). True when it resumed.
template <typename Submit>
absl::StatusOr<bool> ResumeIfCut(v1::LayoutService::Stub& stub, const std::string& job_id,
                                 Submit& submit,
                                 const std::function<void(absl::string_view)>& notice) {
  absl::StatusOr<v1::JobStatus> status = GetJob(stub, job_id);
  if (!status.ok()) return status.status();
  if (status->sealed() ||
      (status->state() != v1::JOB_RECEIVING && status->state() != v1::JOB_RUNNING)) {
    return false;
  }
  // A server-side dataset is read again by the coordinator, which skips the rooms it has.
  const std::string& dataset_path = status->options().dataset_path();
  if (notice) {
    notice(absl::StrFormat("job '%s': %s; %s the rooms from %d on", job_id, status->message(),
                           dataset_path.empty() ? "sending" : "the coordinator reads",
                           status->rooms_received()));
  }
  v1::JobOptions resume;
  resume.set_job_id(job_id);
  resume.set_resume(true);
  resume.set_dataset_path(dataset_path);
  v1::SubmitJobResponse response;
  HL_RETURN_IF_ERROR(submit(resume, status->rooms_received(), &response));
  return true;
}

// What the submission's thread and the event loop tell each other, and the calls each may have
// to cancel. Thread-safe.
class RunControl {
 public:
  // The submission's thread ended; a failure ends the event loop's stream.
  void SubmissionEnded(const absl::Status& status) {
    hl::base::MutexLock lock(&mu_);
    ended_ = status;
    if (!status.ok() && events_ != nullptr) events_->TryCancel();
  }
  // How the submission's thread ended; nullopt while it runs.
  std::optional<absl::Status> submission() const {
    hl::base::MutexLock lock(&mu_);
    return ended_;
  }
  // The run needs no more of the submission: the summary arrived, or the run fails. Its call in
  // progress is cancelled (never half-closed: that would seal the job with part of its rooms), and
  // it starts no other.
  void Stop() {
    hl::base::MutexLock lock(&mu_);
    stopped_ = true;
    if (submit_ != nullptr) submit_->TryCancel();
  }
  bool stopped() const {
    hl::base::MutexLock lock(&mu_);
    return stopped_;
  }
  // The call each side has in progress (null: none). False when the call must not start.
  bool SetSubmitCall(grpc::ClientContext* context) {
    hl::base::MutexLock lock(&mu_);
    submit_ = stopped_ ? nullptr : context;
    return !stopped_;
  }
  bool SetEventsCall(grpc::ClientContext* context) {
    hl::base::MutexLock lock(&mu_);
    const bool failed = ended_.has_value() && !ended_->ok();
    events_ = failed ? nullptr : context;
    return !failed;
  }

 private:
  mutable hl::base::Mutex mu_;
  std::optional<absl::Status> ended_ ABSL_GUARDED_BY(mu_);
  bool stopped_ ABSL_GUARDED_BY(mu_) = false;
  grpc::ClientContext* submit_ ABSL_GUARDED_BY(mu_) = nullptr;
  grpc::ClientContext* events_ ABSL_GUARDED_BY(mu_) = nullptr;
};

}  // namespace

absl::StatusOr<JobClientReport> RunJobClient(const std::shared_ptr<grpc::Channel>& channel,
                                             const Dataset& dataset,
                                             const priors::PriorSource* previews_source,
                                             const JobClientOptions& options) {
  std::unique_ptr<JobInput> input = MemoryInput(dataset);
  return RunJobClient(channel, *input, previews_source, options);
}

absl::StatusOr<JobClientReport> RunJobClient(const std::shared_ptr<grpc::Channel>& channel,
                                             JobInput& input,
                                             const priors::PriorSource* previews_source,
                                             const JobClientOptions& options) {
  const absl::Time start = absl::Now();
  auto stub = v1::LayoutService::NewStub(channel);
  JobClientReport report;
  v1::JobOptions job_options = options.job;
  // The submission's thread reports too: the callbacks are called one at a time.
  hl::base::Mutex callbacks_mu;
  std::function<void(absl::string_view)> notice;
  if (options.on_notice) {
    notice = [&](absl::string_view message) {
      hl::base::MutexLock lock(&callbacks_mu);
      options.on_notice(message);
    };
  }

  Reconnector reconnect(options.reconnect_for, notice);
  if (options.job_id.empty()) {
    // The id is chosen here, before the first room goes out, so that a submission cut by a
    // coordinator restart can be found again and resumed.
    if (job_options.job_id().empty()) job_options.set_job_id(NewJobId());
    report.job_id = job_options.job_id();
    absl::StatusOr<v1::JobStatus> probe = GetJob(*stub, report.job_id);
    // UNAVAILABLE over a connected channel is the coordinator itself answering: up, but not
    // serving yet (recovering its journal, or unable to write it). Reached, so waited for.
    while (absl::IsUnavailable(probe.status()) && channel->GetState(false) == GRPC_CHANNEL_READY) {
      reconnect.Reached();
      if (!reconnect.Wait(probe.status(), "waiting for the coordinator")) break;
      probe = GetJob(*stub, report.job_id);
    }
    reconnect.Reset();
    if (probe.ok()) {
      return absl::AlreadyExistsError(absl::StrCat("job '", report.job_id, "' already exists"));
    } else if (!absl::IsNotFound(probe.status())) {
      return probe.status();
    }
    reconnect.Reached();
  } else {
    report.job_id = options.job_id;
    while (true) {
      absl::StatusOr<v1::JobStatus> status = GetJob(*stub, report.job_id);
      if (status.ok()) {
        reconnect.Reached();
        job_options = status->options();
        break;
      }
      if (!reconnect.Wait(status.status(), "re-attaching")) return status.status();
    }
  }
  if (options.on_job_id) options.on_job_id(report.job_id);

  const int per_room = std::max(1, job_options.layouts_per_room());
  // The coordinator holds a job's last partial shard until more rooms come (or the submission
  // ends): the window holds more than a shard, so that rooms it waits for can always be sent.
  const int shard =
      job_options.shard_size() > 0 ? job_options.shard_size() : SchedulerOptions().shard_size;
  RoomWindow window(options.window_rooms > 0
                        ? std::max<int64_t>(options.window_rooms, int64_t{2} * shard)
                        : std::numeric_limits<int64_t>::max());
  OutputAssembler outputs(per_room, previews_source,
                          codec::LayoutOptionsFromProto(job_options.layout()), options.out_dir,
                          options.previews, notice, &window);

  // What earlier runs of this client received for the job (held until their documents are read).
  EventsFile events_file;
  uint64_t from = options.from_sequence;
  if (!options.out_dir.empty() && options.save_events) {
    const std::string path = EventsFile::PathFor(options.out_dir, report.job_id);
    if (options.job_id.empty()) {
      std::error_code ec;
      fs::remove(path, ec);  // a new job of the same id: nothing earlier belongs to it
    }
    uint64_t saved = 0;
    for (const auto& e : EventsFile::Load(path)) {
      if (e.has_room()) HL_RETURN_IF_ERROR(outputs.Add(e.room()));
      saved = std::max(saved, e.sequence());
    }
    if (from == 0) from = saved + 1;
    HL_RETURN_IF_ERROR(events_file.Open(path));
  }
  if (from == 0) from = 1;

  RunControl control;
  bool input_read = false;  // a pass registered every document of the input
  int64_t batches_sent = 0;
  // One pass over the input from its first document: registers the documents not registered yet,
  // each once the window has room for it, and, with `write`, sends the parseable rooms from
  // submission index `from` on (each with its index, so that rooms the coordinator already has
  // count once) in batches of up to kSubmitBatchRooms rooms or kSubmitBatchBytes bytes. The SK text
  // travels only when results are to carry it: this client writes files from its own. False when
  // it stopped before the end (a write failed, or the run stops).
  auto pass =
      [&](int from_room,
          const std::function<bool(const v1::SubmitJobRequest&)>& write) -> absl::StatusOr<bool> {
    HL_RETURN_IF_ERROR(input.Rewind());
    const bool with_sk = job_options.include_sk_json();
    // Each batch is built in an arena, dropped at once when it has been written.
    google::protobuf::Arena arena;
    auto* batch = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
    size_t bytes = 0;
    bool ok = true;
    auto flush = [&] {
      if (ok && batch->rooms().rooms_size() > 0) {
        ok = write(*batch);
        if (ok) ++batches_sent;
      }
      arena.Reset();
      batch = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
      bytes = 0;
    };
    int index = 0;
    for (size_t document = 0; ok; ++document) {
      std::optional<formats::DatasetItem> item = input.Next();
      if (!item) break;
      const absl::Status error = item->scene.status();
      std::shared_ptr<const formats::SkScene> scene;
      if (error.ok()) scene = std::make_shared<const formats::SkScene>(*std::move(item->scene));
      if (document >= outputs.documents()) {
        const int64_t rooms = scene == nullptr
                                  ? 0
                                  : std::count_if(scene->rooms.begin(), scene->rooms.end(),
                                                  [](const auto& room) { return room.ok(); });
        // Rooms that fit go into the batch being built; before waiting for the window, what
        // waits to be sent goes (its results are what frees the window).
        if (rooms > 0 && !window.TryAdmit(rooms)) {
          if (write) flush();
          if (!ok) return false;  // see below
          RoomWindow::Admitted admitted;
          // Once full, the window is refilled a batch at a time (a quarter of it at most).
          const int64_t refill = std::min<int64_t>(kSubmitBatchRooms, window.limit() / 4);
          while ((admitted = window.Admit(rooms, options.submission_keepalive, refill)) ==
                 RoomWindow::Admitted::kTimedOut) {
            if (!write) continue;
            // The call broke: the rooms it carried may be lost, so the results that would free
            // the window may never come until the submission is resumed. The pass stops here.
            if (!ok) return false;
            // The submission sends nothing while the window is full: an empty batch keeps the
            // coordinator from cutting it as idle.
            v1::SubmitJobRequest keepalive;
            keepalive.mutable_rooms();  // an empty batch
            ok = write(keepalive);
          }
          if (admitted == RoomWindow::Admitted::kStopped) return false;
        }
        HL_RETURN_IF_ERROR(outputs.Register(item->file, scene, error));
      }
      if (scene == nullptr) continue;
      for (const auto& room : scene->rooms) {
        if (!room.ok()) continue;
        if (index++ < from_room || !write) continue;
        if (!ok) break;
        v1::SubmitRoom* submit_room = batch->mutable_rooms()->add_rooms();
        FillSubmitRoom(item->file, *room, with_sk, submit_room);
        submit_room->set_index(index - 1);
        bytes += submit_room->ByteSizeLong();
        if (batch->rooms().rooms_size() >= kSubmitBatchRooms || bytes >= kSubmitBatchBytes) {
          flush();
        }
      }
    }
    if (write) flush();
    if (ok) input_read = true;
    return ok;
  };

  // Sends the options, then (unless the coordinator reads a dataset of its own) a pass from
  // submission index `from_room` on, and half-closes.
  auto submit = [&](const v1::JobOptions& opening, int from_room,
                    v1::SubmitJobResponse* response) -> absl::Status {
    grpc::ClientContext context;
    if (!control.SetSubmitCall(&context)) return absl::CancelledError("the run stopped");
    absl::Cleanup forget = [&] { control.SetSubmitCall(nullptr); };
    auto writer = stub->SubmitJob(&context, response);
    v1::SubmitJobRequest request;
    *request.mutable_options() = opening;
    bool ok = writer->Write(request);
    if (ok && job_options.dataset_path().empty()) {
      absl::StatusOr<bool> sent =
          pass(from_room, [&](const v1::SubmitJobRequest& m) { return writer->Write(m); });
      if (!sent.ok() || control.stopped()) {
        context.TryCancel();
        (void)writer->Finish();
        return sent.ok() ? absl::CancelledError("the run stopped") : sent.status();
      }
      ok = *sent;
    }
    writer->WritesDone();
    return FromGrpc(writer->Finish());
  };

  // The submission's own thread: it waits for the window while the event loop below receives
  // the results that make room.
  auto submission = [&]() -> absl::Status {
    Reconnector resubmit(options.reconnect_for, notice);
    resubmit.Reached();
    int64_t batches_seen = 0;
    // Progress since the last fault: the next fault gets a whole window again.
    auto progressed = [&] {
      if (batches_sent != batches_seen) resubmit.Reset();
      batches_seen = batches_sent;
    };
    if (options.job_id.empty()) {
      bool created = false;  // the coordinator may have the job (an earlier attempt reached it)
      int lookups = 0;       // ALREADY_EXISTS taken as "created by the attempt that was cut"
      while (!control.stopped()) {
        v1::SubmitJobResponse response;
        absl::Status s;
        if (!created) {
          s = submit(job_options, 0, &response);
          // (A job of that id this principal cannot see exists too, but only with a chosen id.)
          if (absl::IsAlreadyExists(s) && resubmit.retried() && ++lookups <= 3) {
            created = true;  // the attempt that was cut had created it
            continue;
          }
        } else {
          absl::StatusOr<bool> resumed = ResumeIfCut(*stub, report.job_id, submit, notice);
          if (!resumed.ok() && absl::IsNotFound(resumed.status())) {
            created = false;  // the coordinator died before it journalled the job
            continue;
          }
          s = resumed.status();
        }
        if (s.ok()) break;
        progressed();
        if (control.stopped() || !resubmit.Wait(s, "submitting")) return s;
        created = true;
      }
    } else {
      while (!control.stopped()) {
        absl::Status s = ResumeIfCut(*stub, report.job_id, submit, notice).status();
        if (s.ok()) break;
        progressed();
        if (control.stopped() || !resubmit.Wait(s, "re-attaching")) return s;
      }
    }
    // Nothing (more) to send: the documents the submission did not read are registered still,
    // for their output files and records.
    if (!input_read && !control.stopped()) return pass(0, nullptr).status();
    return absl::OkStatus();
  };
  std::thread submitter([&] { control.SubmissionEnded(submission()); });
  // Whatever ends the run stops the submission and waits for its thread.
  absl::Cleanup join = [&] {
    control.Stop();
    window.Stop();
    if (submitter.joinable()) submitter.join();
  };

  // Each batch is parsed into an arena, dropped at once when it has been handled.
  google::protobuf::Arena arena;
  while (!report.finished) {
    grpc::ClientContext context;
    // NOT_FOUND from a stream opened before the submission ended may be a job not created yet.
    const bool submission_ended = control.submission().has_value();
    if (!control.SetEventsCall(&context)) break;  // the submission failed
    v1::StreamJobEventsRequest request;
    request.set_job_id(report.job_id);
    request.set_from_sequence(from);
    auto reader = stub->StreamJobEvents(&context, request);
    while (true) {
      auto* batch = google::protobuf::Arena::CreateMessage<v1::JobEventBatch>(&arena);
      if (!reader->Read(batch)) break;
      for (const v1::JobEvent& event : batch->events()) {
        if (event.sequence() != 0) {  // durable: handled once, even if a reconnect resends it
          if (event.sequence() < from) continue;
          from = event.sequence() + 1;
        }
        if (event.has_room()) {
          ++report.received;
          report.last_sequence = event.sequence();
          events_file.Append(event);
          if (options.on_room) {
            hl::base::MutexLock lock(&callbacks_mu);
            options.on_room(event);
          }
          HL_RETURN_IF_ERROR(outputs.Add(event.room()));
          reconnect.Reset();
        } else if (event.has_summary()) {
          report.last_sequence = event.sequence();
          report.finished = true;
          report.summary = event.summary();
        }
      }
      events_file.Flush();
      if (options.on_progress) {
        hl::base::MutexLock lock(&callbacks_mu);
        options.on_progress(static_cast<int64_t>(outputs.received()), outputs.rooms() * per_room,
                            absl::ToDoubleSeconds(absl::Now() - start));
      }
      arena.Reset();
    }
    absl::Status status = FromGrpc(reader->Finish());
    control.SetEventsCall(nullptr);
    if (report.finished) break;
    const std::optional<absl::Status> submitted = control.submission();
    if (submitted.has_value() && !submitted->ok()) break;
    if (absl::IsNotFound(status) && !submission_ended) {
      // The submission had not created the job yet.
      absl::SleepFor(absl::Milliseconds(20));
      continue;
    }
    if (status.ok()) {
      // The coordinator closed the stream without the summary (it is shutting down).
      status = absl::UnavailableError(
          absl::StrCat("job '", report.job_id, "': stream ended before the job's summary"));
    }
    if (!reconnect.Wait(status, "receiving events")) return status;
  }
  if (!report.finished) {  // the submission failed
    const absl::Status failed = control.submission().value_or(absl::OkStatus());
    return failed.ok() ? absl::UnknownError("the event stream ended without the summary") : failed;
  }
  // No more results come: the window holds nothing from now on, a submission still under way
  // (only after a cancel) stops, and the documents it did not read are registered for their
  // records.
  outputs.NoMoreResults();
  control.Stop();
  submitter.join();
  if (!input_read) HL_RETURN_IF_ERROR(pass(0, nullptr).status());
  report.max_rooms_held = window.max_held();
  report.room_batches_sent = batches_sent;
  report.records = outputs.Records();
  if (!options.out_dir.empty()) {
    HL_RETURN_IF_ERROR(pipeline::WriteRecordFiles(options.out_dir, report.records));
  }
  report.seconds = absl::ToDoubleSeconds(absl::Now() - start);
  return report;
}

}  // namespace hl::coordinator
