#include "coordinator/job_client.h"

#include <google/protobuf/arena.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "codec/codec.h"
#include "coordinator/scheduler.h"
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

// Where each submission index of the dataset sits, and what is known of each (file, layout).
class OutputAssembler {
 public:
  OutputAssembler(const Dataset& dataset, int per_room, const priors::PriorSource* source,
                  const layout::LayoutOptions& options, std::string out_dir, bool previews,
                  std::function<void(absl::string_view)> notice)
      : dataset_(dataset),
        per_room_(per_room),
        options_(options),
        out_dir_(std::move(out_dir)),
        previews_(previews && source != nullptr),
        notice_(std::move(notice)) {
    static const auto* empty = store::NewMemoryStore().release();
    source_ = source ? source : empty;
    for (size_t f = 0; f < dataset.scenes.size(); ++f) {
      if (!dataset.scenes[f].ok()) continue;
      int parseable = 0;
      first_[f] = static_cast<int>(positions_.size());
      for (size_t r = 0; r < dataset.scenes[f]->rooms.size(); ++r) {
        if (!dataset.scenes[f]->rooms[r].ok()) continue;
        positions_.push_back({f, r});
        ++parseable;
      }
      expected_[f] = parseable;
    }
  }

  size_t submissions() const { return positions_.size(); }

  // Files with no room to wait for are written at once, as `hyperlayout layout` does.
  absl::Status WriteEmptyFiles() {
    if (out_dir_.empty()) return absl::OkStatus();
    for (const auto& [f, n] : expected_) {
      if (n != 0) continue;
      for (int k = 0; k < per_room_; ++k) HL_RETURN_IF_ERROR(WriteFile(f, k));
    }
    return absl::OkStatus();
  }

  // Takes one room result; writes the file once all its rooms have results for that layout. Only
  // the record is kept after that.
  absl::Status Add(const v1::RoomResult& result) {
    const int index = result.room_index();
    const int layout_index = result.layout_index();
    if (index < 0 || index >= static_cast<int>(positions_.size())) return absl::OkStatus();
    const auto key = std::make_pair(index, layout_index);
    const auto [f, r] = positions_[index];
    const int objects = static_cast<int>((*dataset_.scenes[f]).rooms[r]->room.objects.size());
    if (!records_.emplace(key, RecordOf(result, objects)).second) return absl::OkStatus();
    if (out_dir_.empty()) return absl::OkStatus();
    if (!result.has_error()) {
      scene::RoomLayout& layout = pending_[key];
      layout = codec::RoomLayoutFromProto(result.layout());
      layout.layout_index = layout_index;
    }
    int& count = counts_[{f, layout_index}];
    ++count;
    if (count == expected_[f]) return WriteFile(f, layout_index);
    return absl::OkStatus();
  }

  size_t received() const { return records_.size(); }

  // Every (room, layout) of the dataset in input order, as pipeline::LayoutInputs lists them.
  std::vector<layout::RoomRecord> Records() const {
    std::vector<layout::RoomRecord> records;
    int index = 0;
    for (size_t f = 0; f < dataset_.scenes.size(); ++f) {
      const std::string& file = dataset_.files[f];
      if (!dataset_.scenes[f].ok()) {
        records.push_back(
            {file, "", 0, false, std::string(dataset_.scenes[f].status().message()), 0, {}});
        continue;
      }
      const formats::SkScene& scene = *dataset_.scenes[f];
      if (scene.rooms.empty()) {
        records.push_back({file,
                           "",
                           0,
                           false,
                           absl::StrFormat("file '%s': rooms: empty room list", file),
                           0,
                           {}});
      }
      for (const auto& room : scene.rooms) {
        for (int k = 0; k < per_room_; ++k) {
          layout::RoomRecord record;
          record.file = file;
          record.layout_index = k;
          if (!room.ok()) {
            record.error = std::string(room.status().message());
          } else {
            auto it = records_.find({index, k});
            if (it != records_.end()) {
              record = it->second;
              record.file = file;
            } else {
              record.room_id = room->room.id;
              record.objects = static_cast<int>(room->room.objects.size());
              record.error = "no result";
            }
          }
          records.push_back(std::move(record));
        }
        if (room.ok()) ++index;
      }
      if (auto it = file_errors_.find(f); it != file_errors_.end()) {
        std::vector<layout::RoomRecord> errors = it->second;
        std::sort(errors.begin(), errors.end(),
                  [](const auto& a, const auto& b) { return a.layout_index < b.layout_index; });
        records.insert(records.end(), errors.begin(), errors.end());
      }
    }
    return records;
  }

 private:
  absl::Status WriteFile(size_t f, int k) {
    const formats::SkScene& scene = *dataset_.scenes[f];
    std::vector<scene::RoomLayout> layouts;
    for (int i = first_[f]; i < static_cast<int>(positions_.size()) && positions_[i].first == f;
         ++i) {
      auto it = pending_.find({i, k});
      if (it == pending_.end()) continue;  // the room failed
      layouts.push_back(std::move(it->second));
      pending_.erase(it);
    }
    absl::Status written = pipeline::WriteFileOutputs(scene, layouts, k, per_room_, *source_,
                                                      options_, out_dir_, previews_);
    if (written.code() == absl::StatusCode::kInvalidArgument) {
      // The document cannot be written back (e.g. two rooms of one id): a per-file result, as
      // `hyperlayout layout` reports it; the other files go on.
      if (notice_) notice_(written.message());
      file_errors_[f].push_back(
          {dataset_.files[f], "", k, false, std::string(written.message()), 0, {}});
      return absl::OkStatus();
    }
    return written;
  }

  const Dataset& dataset_;
  const int per_room_;
  const priors::PriorSource* source_ = nullptr;
  const layout::LayoutOptions options_;
  const std::string out_dir_;
  const bool previews_;
  const std::function<void(absl::string_view)> notice_;
  std::vector<std::pair<size_t, size_t>> positions_;           // submission index -> (file, room)
  std::map<size_t, int> expected_;                             // file -> parseable rooms
  std::map<size_t, int> first_;                                // file -> its first submission index
  std::map<std::pair<size_t, int>, int> counts_;               // (file, layout) -> results
  std::map<std::pair<int, int>, layout::RoomRecord> records_;  // (submission, layout) -> record
  std::map<std::pair<int, int>, scene::RoomLayout> pending_;   // layouts of unwritten files
  std::map<size_t, std::vector<layout::RoomRecord>> file_errors_;  // file -> files not written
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

}  // namespace

absl::StatusOr<JobClientReport> RunJobClient(const std::shared_ptr<grpc::Channel>& channel,
                                             const Dataset& dataset,
                                             const priors::PriorSource* previews_source,
                                             const JobClientOptions& options) {
  const absl::Time start = absl::Now();
  auto stub = v1::LayoutService::NewStub(channel);
  JobClientReport report;
  v1::JobOptions job_options = options.job;

  // Sends the options, then every parseable room from submission index `from` on (each with its
  // index, so that rooms the coordinator already has count once), and half-closes.
  auto submit = [&](const v1::JobOptions& opening, int from,
                    v1::SubmitJobResponse* response) -> absl::Status {
    grpc::ClientContext context;
    auto writer = stub->SubmitJob(&context, response);
    v1::SubmitJobRequest request;
    *request.mutable_options() = opening;
    bool ok = writer->Write(request);
    if (job_options.dataset_path().empty()) {
      // Rooms go in batches of up to kSubmitBatchRooms rooms or kSubmitBatchBytes bytes. The SK
      // text travels only when results are to carry it: this client writes files from its own.
      // Each batch is built in an arena, dropped at once when it has been written.
      const bool with_sk = job_options.include_sk_json();
      google::protobuf::Arena arena;
      auto* batch = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
      size_t bytes = 0;
      auto flush = [&] {
        if (ok && batch->rooms().rooms_size() > 0) ok = writer->Write(*batch);
        arena.Reset();
        batch = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
        bytes = 0;
      };
      int index = 0;
      for (size_t f = 0; f < dataset.scenes.size() && ok; ++f) {
        if (!dataset.scenes[f].ok()) continue;
        for (const auto& room : dataset.scenes[f]->rooms) {
          if (!ok) break;
          if (!room.ok()) continue;
          if (index++ < from) continue;
          v1::SubmitRoom* submit_room = batch->mutable_rooms()->add_rooms();
          FillSubmitRoom(dataset.files[f], *room, with_sk, submit_room);
          submit_room->set_index(index - 1);
          bytes += submit_room->ByteSizeLong();
          if (batch->rooms().rooms_size() >= kSubmitBatchRooms || bytes >= kSubmitBatchBytes) {
            flush();
          }
        }
      }
      flush();
    }
    writer->WritesDone();
    return FromGrpc(writer->Finish());
  };
  Reconnector reconnect(options.reconnect_for, options.on_notice);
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
    if (options.on_job_id) options.on_job_id(report.job_id);
    bool created = false;  // the coordinator may have the job (an earlier attempt reached it)
    int lookups = 0;       // ALREADY_EXISTS taken as "created by the attempt that was cut"
    while (true) {
      v1::SubmitJobResponse response;
      absl::Status s;
      if (!created) {
        s = submit(job_options, 0, &response);
        // (A job of that id this principal cannot see exists too, but only with a chosen id.)
        if (absl::IsAlreadyExists(s) && reconnect.retried() && ++lookups <= 3) {
          created = true;  // the attempt that was cut had created it
          continue;
        }
      } else {
        absl::StatusOr<bool> resumed = ResumeIfCut(*stub, report.job_id, submit, options.on_notice);
        if (!resumed.ok() && absl::IsNotFound(resumed.status())) {
          created = false;  // the coordinator died before it journalled the job
          continue;
        }
        s = resumed.status();
      }
      if (s.ok()) break;
      if (!reconnect.Wait(s, "submitting")) return s;
      created = true;
    }
  } else {
    report.job_id = options.job_id;
    while (true) {
      absl::StatusOr<v1::JobStatus> status = GetJob(*stub, report.job_id);
      absl::Status s = status.status();
      if (status.ok()) {
        reconnect.Reached();
        job_options = status->options();
        s = ResumeIfCut(*stub, report.job_id, submit, options.on_notice).status();
      }
      if (s.ok()) break;
      if (!reconnect.Wait(s, "re-attaching")) return s;
    }
    if (options.on_job_id) options.on_job_id(report.job_id);
  }

  const int per_room = std::max(1, job_options.layouts_per_room());
  OutputAssembler outputs(dataset, per_room, previews_source,
                          codec::LayoutOptionsFromProto(job_options.layout()), options.out_dir,
                          options.previews, options.on_notice);
  HL_RETURN_IF_ERROR(outputs.WriteEmptyFiles());

  // What earlier runs of this client received for the job.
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

  // Each batch is parsed into an arena, dropped at once when it has been handled.
  google::protobuf::Arena arena;
  const int64_t total = static_cast<int64_t>(outputs.submissions()) * per_room;
  while (!report.finished) {
    grpc::ClientContext context;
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
          if (options.on_room) options.on_room(event);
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
        options.on_progress(static_cast<int64_t>(outputs.received()), total,
                            absl::ToDoubleSeconds(absl::Now() - start));
      }
      arena.Reset();
    }
    absl::Status status = FromGrpc(reader->Finish());
    if (report.finished) break;
    if (status.ok()) {
      // The coordinator closed the stream without the summary (it is shutting down).
      status = absl::UnavailableError(
          absl::StrCat("job '", report.job_id, "': stream ended before the job's summary"));
    }
    if (!reconnect.Wait(status, "receiving events")) return status;
  }
  report.records = outputs.Records();
  if (!options.out_dir.empty()) {
    HL_RETURN_IF_ERROR(pipeline::WriteRecordFiles(options.out_dir, report.records));
  }
  report.seconds = absl::ToDoubleSeconds(absl::Now() - start);
  return report;
}

}  // namespace hl::coordinator
