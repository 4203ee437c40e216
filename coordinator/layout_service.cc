#include <google/protobuf/arena.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "codec/codec.h"
#include "coordinator/clock.h"
#include "coordinator/room_intake.h"
#include "coordinator/services.h"
#include "core/base/mutex.h"
#include "hyperlayout/v1/intake.pb.h"
#include "spdlog/spdlog.h"

namespace hl::coordinator {

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

namespace {

// Runs `fn` on the executor and returns its value.
template <typename T, typename Fn>
T OnExecutor(SerialExecutor* executor, Fn fn) {
  std::optional<T> out;
  executor->RunSync([&] { out.emplace(fn()); });
  if (!out) return T(absl::UnavailableError("coordinator is shutting down"));
  return *std::move(out);
}

// Appends to *errors the error results of `item` (a dataset's document): the document that
// cannot be read, or has no room, or each room of it that cannot be parsed; each names the file.
void AddDatasetErrors(const formats::DatasetItem& item,
                      std::vector<std::pair<std::string, absl::Status>>* errors) {
  const std::string& file = item.file;
  auto named = [&file](const absl::Status& status) {
    if (absl::StrContains(status.message(), absl::StrCat("'", file, "'"))) return status;
    return absl::Status(status.code(), absl::StrCat("file '", file, "': ", status.message()));
  };
  if (!item.scene.ok()) {
    errors->emplace_back(file, named(item.scene.status()));
    return;
  }
  if (item.scene->rooms.empty()) {
    errors->emplace_back(file, absl::InvalidArgumentError(
                                   absl::StrCat("file '", file, "': rooms: empty room list")));
  }
  for (const auto& room : item.scene->rooms) {
    if (!room.ok()) errors->emplace_back(file, named(room.status()));
  }
}

// Bounds the room batches one submission has posted to the executor and that have not run yet:
// while the window is full the stream reads no further message, so a client faster than the
// scheduler is held back by the stream's flow control instead of filling the coordinator's memory
// with rooms waiting for the executor.
class PostWindow {
 public:
  explicit PostWindow(int limit) : state_(std::make_shared<State>()), limit_(limit) {}

  // Waits until the window has room, then posts `fn`. The slot is freed when `fn` has run or is
  // dropped (an executor shutting down).
  void Post(SerialExecutor* executor, std::function<void()> fn) {
    {
      hl::base::MutexLock lock(&state_->mu);
      struct Args {
        State* state;
        int limit;
      } args{state_.get(), limit_};
      auto has_room = [](Args* a)
                          ABSL_NO_THREAD_SAFETY_ANALYSIS { return a->state->posted < a->limit; };
      state_->mu.Await(absl::Condition(+has_room, &args));
      ++state_->posted;
    }
    auto slot = std::shared_ptr<void>(nullptr, [state = state_](void*) {
      hl::base::MutexLock lock(&state->mu);
      --state->posted;
    });
    executor->Post([fn = std::move(fn), slot = std::move(slot)]() mutable {
      fn();
      slot.reset();
    });
  }

 private:
  struct State {
    hl::base::Mutex mu;
    int posted ABSL_GUARDED_BY(mu) = 0;
  };
  std::shared_ptr<State> state_;
  const int limit_;
};

// Room batches of one submission waiting for the executor (PostWindow): at most 64 messages.
constexpr int kPostedBatchesPerSubmission = 64;

constexpr size_t kEventsPerRead = 256;
// A batch stays well under the clients' default 4 MB receive limit (a room result is a few kB).
constexpr size_t kBatchBytes = 1 << 20;

// Writes `events` in batches of at most kBatchBytes (one event at least). False when the client
// went away. The batch borrows the log's events rather than copying them: it is handed them with
// UnsafeArenaAddAllocated and gives them back before it is destroyed (serialising a message only
// reads it; its cached sizes are atomic).
bool WriteEvents(grpc::ServerWriter<v1::JobEventBatch>* writer,
                 const std::vector<std::shared_ptr<const v1::JobEvent>>& events) {
  v1::JobEventBatch batch;
  auto give_back = [&batch] {
    while (batch.events_size() > 0) batch.mutable_events()->UnsafeArenaReleaseLast();
  };
  size_t bytes = 0;
  bool ok = true;
  for (const auto& event : events) {
    const size_t size = event->ByteSizeLong();
    if (batch.events_size() > 0 && bytes + size > kBatchBytes) {
      ok = writer->Write(batch);
      give_back();
      bytes = 0;
      if (!ok) return false;
    }
    bytes += size;
    batch.mutable_events()->UnsafeArenaAddAllocated(const_cast<v1::JobEvent*>(event.get()));
  }
  if (batch.events_size() > 0) ok = writer->Write(batch);
  give_back();
  return ok;
}

// Well-formed UTF-8 (no overlongs, surrogates or code points above U+10FFFF).
bool IsUtf8(absl::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07u;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;  // cut short
    for (size_t k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3Fu);
    }
    static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

// The bytes of one message.
bool BufferBytes(const grpc::ByteBuffer& buffer, std::string* out) {
  std::vector<grpc::Slice> slices;
  if (!buffer.Dump(&slices).ok()) return false;
  out->clear();
  for (const grpc::Slice& slice : slices) {
    out->append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  return true;
}

template <typename Message>
bool ParseBuffer(const grpc::ByteBuffer& buffer, Message* message) {
  std::string bytes;
  return BufferBytes(buffer, &bytes) && message->ParseFromString(bytes);
}

}  // namespace

// Holds one of a principal's open submission streams for as long as the call runs.
class LayoutServiceImpl::SubmissionSlot {
 public:
  SubmissionSlot(LayoutServiceImpl* service, grpc::ServerContext* context, std::string principal)
      : service_(service) {
    hl::base::MutexLock lock(&service_->submissions_mu_);
    int& open = service_->submissions_per_principal_[principal];
    if (open >= service_->options_.max_open_submissions) {
      status_ = absl::ResourceExhaustedError(
          absl::StrCat("principal '", principal, "' has ", open,
                       " submissions open already (the limit); finish or cancel one"));
      return;
    }
    ++open;
    id_ = service_->next_submission_++;
    service_->submissions_.emplace(id_, OpenSubmission{context, std::move(principal), SteadyNow()});
  }
  ~SubmissionSlot() {
    if (id_ == 0) return;
    hl::base::MutexLock lock(&service_->submissions_mu_);
    auto it = service_->submissions_.find(id_);
    if (--service_->submissions_per_principal_[it->second.principal] == 0) {
      service_->submissions_per_principal_.erase(it->second.principal);
    }
    service_->submissions_.erase(it);
  }
  SubmissionSlot(const SubmissionSlot&) = delete;
  SubmissionSlot& operator=(const SubmissionSlot&) = delete;

  const absl::Status& status() const { return status_; }
  // The stream received something.
  void Touch() {
    hl::base::MutexLock lock(&service_->submissions_mu_);
    service_->submissions_[id_].last_activity = SteadyNow();
  }
  bool cancelled_idle() {
    hl::base::MutexLock lock(&service_->submissions_mu_);
    return service_->submissions_[id_].cancelled_idle;
  }

 private:
  LayoutServiceImpl* const service_;
  uint64_t id_ = 0;
  absl::Status status_;
};

// Holds one of a principal's waiting calls (StreamJobEvents, LayoutRoom) while the call runs.
class LayoutServiceImpl::WaitingCallSlot {
 public:
  WaitingCallSlot(LayoutServiceImpl* service, std::string principal)
      : service_(service), principal_(std::move(principal)) {
    hl::base::MutexLock lock(&service_->submissions_mu_);
    int& open = service_->waiting_calls_per_principal_[principal_];
    if (open >= service_->options_.max_waiting_calls) {
      status_ = absl::ResourceExhaustedError(absl::StrCat(
          "principal '", principal_, "' has ", open,
          " event streams and LayoutRoom calls open already (the limit); end one first"));
      return;
    }
    ++open;
    held_ = true;
  }
  ~WaitingCallSlot() {
    if (!held_) return;
    hl::base::MutexLock lock(&service_->submissions_mu_);
    if (--service_->waiting_calls_per_principal_[principal_] == 0) {
      service_->waiting_calls_per_principal_.erase(principal_);
    }
  }
  WaitingCallSlot(const WaitingCallSlot&) = delete;
  WaitingCallSlot& operator=(const WaitingCallSlot&) = delete;

  const absl::Status& status() const { return status_; }

 private:
  LayoutServiceImpl* const service_;
  const std::string principal_;
  bool held_ = false;
  absl::Status status_;
};

void LayoutServiceImpl::CancelIdleSubmissions() {
  const absl::Time now = SteadyNow();
  hl::base::MutexLock lock(&submissions_mu_);
  for (auto& [id, open] : submissions_) {
    if (!open.cancelled_idle && now - open.last_activity > options_.submission_idle_timeout) {
      open.cancelled_idle = true;
      open.context->TryCancel();
    }
  }
}

grpc::Status RecoveryGate::Check() const {
  if (recovered_ == nullptr || recovered_->load(std::memory_order_acquire)) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                      "the coordinator is recovering its journal; try again shortly");
}

absl::Status LayoutServiceImpl::CheckAccess(const rpc::Principal& principal,
                                            const std::string& job_id) const {
  absl::StatusOr<std::string> owner = scheduler_->JobOwner(job_id);
  if (!owner.ok()) return owner.status();
  if (!principal.admin() && *owner != principal.name) {
    return absl::NotFoundError(absl::StrCat("job '", job_id, "' not found"));
  }
  return absl::OkStatus();
}

LayoutServiceImpl::LayoutServiceImpl(Scheduler* scheduler, SerialExecutor* executor,
                                     ServiceOptions options,
                                     std::shared_ptr<const rpc::Authenticator> auth)
    : scheduler_(scheduler),
      executor_(executor),
      options_(std::move(options)),
      auth_(std::move(auth)) {
  // SubmitJob (method 0) reads its messages as bytes and parses them itself: gRPC's own parse
  // cannot tell a message it failed to parse from the client's half-close (Read returns false for
  // both), which would end the submission early and silently. The handler is a bidi one that
  // writes one response, which is what a client-streaming call is on the wire.
  MarkMethodStreamed(
      0, new grpc::internal::BidiStreamingHandler<LayoutServiceImpl, grpc::ByteBuffer,
                                                  grpc::ByteBuffer>(
             [](LayoutServiceImpl* service, grpc::ServerContext* context,
                grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>* stream) {
               v1::SubmitJobResponse response;
               grpc::Status status = service->SubmitJobStream(context, stream, &response);
               if (status.ok()) {
                 grpc::ByteBuffer out;
                 bool own = false;
                 status = grpc::SerializationTraits<v1::SubmitJobResponse>::Serialize(response,
                                                                                      &out, &own);
                 if (status.ok() && !stream->Write(out)) {
                   status = grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
                 }
               }
               return status;
             },
             this));
}

grpc::Status LayoutServiceImpl::SubmitJob(grpc::ServerContext*,
                                          grpc::ServerReader<v1::SubmitJobRequest>*,
                                          v1::SubmitJobResponse*) {
  return grpc::Status(grpc::StatusCode::INTERNAL, "SubmitJob: served by SubmitJobStream");
}

grpc::Status LayoutServiceImpl::SubmitJobStream(
    grpc::ServerContext* context,
    grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>* reader,
    v1::SubmitJobResponse* response) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  SubmissionSlot slot(this, context, principal->name);
  if (!slot.status().ok()) return ToGrpc(slot.status());
  grpc::ByteBuffer first;
  if (!reader->Read(&first)) {
    if (slot.cancelled_idle()) {
      return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                          "SubmitJob: no options within the idle timeout");
    }
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "SubmitJob: the stream carried no options");
  }
  v1::SubmitJobRequest request;
  if (!ParseBuffer(first, &request)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "SubmitJob: the first message (the job's options) cannot be parsed (a "
                        "string field that is not UTF-8?)");
  }
  if (!request.has_options()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "SubmitJob: the first message must carry the job's options");
  }
  const v1::JobOptions options = request.options();
  // A server-side dataset is opened, and its first document read, before the job exists, so a
  // bad path (or a dataset without a document) creates no job. The rest is read as the scheduler
  // takes the rooms.
  std::unique_ptr<formats::DatasetReader> dataset;
  std::optional<formats::DatasetItem> first_item;
  if (!options.dataset_path().empty()) {
    absl::StatusOr<std::unique_ptr<formats::DatasetReader>> opened =
        formats::DatasetReader::OpenConfined(options.dataset_path(), options_.datasets);
    if (!opened.ok()) return ToGrpc(opened.status());
    dataset = *std::move(opened);
    first_item = dataset->Next();
    if (!first_item) {
      return ToGrpc(absl::InvalidArgumentError(
          absl::StrCat("dataset_path '", options.dataset_path(),
                       "': no SK-format (.json or .jsonl) document, no room")));
    }
  }
  // A new job, or (resume) the rest of the submission of one that did not finish.
  int next_index = 0;       // the job's position of the next room
  uint64_t submission = 0;  // which of the job's submissions this stream is
  absl::StatusOr<std::string> job_id = absl::UnknownError("no job");
  bool include_sk_json = options.include_sk_json();
  int job_layouts = std::max(1, options.layouts_per_room());
  if (options.resume()) {
    // A job reads its rooms from the stream or from its dataset, on resume as at first: the
    // dataset is read again from the start and the rooms the job has are skipped.
    absl::StatusOr<int> have = OnExecutor<absl::StatusOr<int>>(executor_, [&] {
      if (absl::Status s = CheckAccess(*principal, options.job_id()); !s.ok()) {
        return absl::StatusOr<int>(s);
      }
      absl::StatusOr<v1::JobStatus> job = scheduler_->GetJob(options.job_id());
      if (!job.ok()) return absl::StatusOr<int>(job.status());
      const std::string& dataset_path = job->options().dataset_path();
      if (dataset_path != options.dataset_path()) {
        return absl::StatusOr<int>(absl::InvalidArgumentError(
            dataset_path.empty()
                ? absl::StrCat("SubmitJob: job '", options.job_id(),
                               "' takes its rooms from the stream; resume it without a "
                               "dataset_path")
                : absl::StrCat("SubmitJob: job '", options.job_id(), "' reads the dataset '",
                               dataset_path, "'; resume it with that dataset_path")));
      }
      include_sk_json = job->options().include_sk_json();
      job_layouts = std::max(1, job->options().layouts_per_room());
      absl::StatusOr<int> resumed = scheduler_->ResumeSubmission(options.job_id());
      if (resumed.ok()) submission = scheduler_->Submission(options.job_id()).value_or(0);
      return resumed;
    });
    if (!have.ok()) return ToGrpc(have.status());
    next_index = *have;
    job_id = options.job_id();
  } else {
    job_id = OnExecutor<absl::StatusOr<std::string>>(executor_, [&] {
      const int active = scheduler_->ActiveJobs(principal->name);
      if (active >= options_.max_active_jobs) {
        return absl::StatusOr<std::string>(absl::ResourceExhaustedError(
            absl::StrCat("principal '", principal->name, "' has ", active,
                         " jobs receiving or running (the limit); wait for one or cancel it")));
      }
      absl::StatusOr<std::string> created = scheduler_->CreateJob(options, principal->name);
      if (created.ok()) submission = scheduler_->Submission(*created).value_or(0);
      return created;
    });
  }
  if (!job_id.ok()) return ToGrpc(job_id.status());
  response->set_job_id(*job_id);
  // Rooms are validated and encoded here, on the stream's thread, and handed to the scheduler one
  // message at a time (a batch costs one trip through the executor).
  int accepted = 0;
  absl::Status index_error;  // a room past the next index: the submission stops
  // RESOURCE_EXHAUSTED when one more room would take the job past its rooms or room layouts.
  auto past_job_limits = [&]() -> absl::Status {
    if (next_index >= options_.max_rooms_per_job) {
      return absl::ResourceExhaustedError(
          absl::StrCat("job '", *job_id, "': more than ", options_.max_rooms_per_job,
                       " rooms (the limit per job); the submission stopped"));
    }
    if ((next_index + int64_t{1}) * job_layouts > options_.max_layouts_per_job) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "job '", *job_id, "': more than ", options_.max_layouts_per_job,
          " room layouts (rooms x layouts_per_room, the limit per job); the submission stopped"));
    }
    return absl::OkStatus();
  };
  PostWindow window(kPostedBatchesPerSubmission);
  auto add = [&](absl::Span<v1::SubmitRoom* const> given) {
    // Rooms the job already has (resent after a resume) count once; a gap stops the submission.
    const SubmissionMark mark{submission, next_index};
    std::vector<v1::SubmitRoom*> rooms;
    for (v1::SubmitRoom* room : given) {
      if (!index_error.ok()) break;
      if (room->has_index() && room->index() < 0) {
        index_error = absl::InvalidArgumentError(
            absl::StrCat("job '", *job_id, "': room '", ClipForMessage(room->room().id()),
                         "' has index ", room->index(), " (negative)"));
        break;
      }
      if (room->has_index() && room->index() < next_index) continue;
      if (room->has_index() && room->index() > next_index) {
        index_error = absl::InvalidArgumentError(absl::StrCat(
            "job '", *job_id, "': room '", ClipForMessage(room->room().id()), "' has index ",
            room->index(), " but the next room of the job is ", next_index));
        break;
      }
      if (index_error = past_job_limits(); !index_error.ok()) break;
      rooms.push_back(room);
      ++next_index;
    }
    if (rooms.empty()) return;
    std::vector<EncodedRoom> encoded;
    std::vector<absl::Status> validation;
    encoded.reserve(rooms.size());
    validation.reserve(rooms.size());
    for (v1::SubmitRoom* room : rooms) {
      validation.push_back(NormalizeRoom(room, options_.room));
      if (validation.back().ok()) {
        encoded.push_back(EncodeRoom(room));
      } else {  // only its error result is ever made: the (maybe huge) payload is not kept
        EncodedRoom& rejected = encoded.emplace_back();
        rejected.id = ClipForMessage(room->room().id());
        rejected.entry.set_file(ClipForMessage(room->file()));
      }
    }
    accepted += static_cast<int>(rooms.size());
    window.Post(executor_, [this, id = *job_id, encoded = std::move(encoded),
                            validation = std::move(validation), mark]() mutable {
      // Dropped (an error) after a cancel, or behind a batch the journal refused: the client
      // resumes from the rooms the job has.
      (void)scheduler_->AddRooms(id, std::move(encoded), validation, &mark);
    });
  };
  if (dataset != nullptr) {
    // Documents (or rooms of documents) of the dataset that cannot be read: one error result
    // each, after the rooms (so that the rooms' submission indices are those a client reading
    // the same dataset counts). Only their statuses are kept until then.
    std::vector<std::pair<std::string, absl::Status>> dataset_errors;
    int dataset_rooms = 0;  // rooms read; the errors' indices follow theirs
    // One batch is built here at a time; `window` holds the reader back while the executor has
    // kPostedBatchesPerSubmission batches of this submission waiting. Reading is the
    // submission's activity (the client has nothing more to send), so each batch touches the
    // idle timer.
    constexpr size_t kDatasetBatch = 64;
    std::vector<v1::SubmitRoom> batch;
    auto flush = [&] {
      slot.Touch();
      std::vector<v1::SubmitRoom*> rooms;
      rooms.reserve(batch.size());
      for (v1::SubmitRoom& room : batch) rooms.push_back(&room);
      add(rooms);
      batch.clear();
    };
    for (std::optional<formats::DatasetItem> item = std::move(first_item);
         item && index_error.ok() && !context->IsCancelled(); item = dataset->Next()) {
      AddDatasetErrors(*item, &dataset_errors);
      if (!item->scene.ok()) continue;
      for (const auto& room : item->scene->rooms) {
        if (!room.ok()) continue;
        v1::SubmitRoom& submit_room = batch.emplace_back();
        FillSubmitRoom(item->file, *room, include_sk_json, &submit_room);
        submit_room.set_index(dataset_rooms++);  // the rooms a resumed job has are skipped
        if (batch.size() == kDatasetBatch) flush();
      }
    }
    if (!batch.empty()) flush();
    if (!dataset_errors.empty() && index_error.ok() && !context->IsCancelled()) {
      std::vector<EncodedRoom> rejected;
      std::vector<absl::Status> validation;
      for (size_t e = 0; e < dataset_errors.size(); ++e) {
        // Posted before a cut (the job has them): counted once.
        if (dataset_rooms + static_cast<int64_t>(e) < next_index) continue;
        auto& [file, error] = dataset_errors[e];
        EncodedRoom& room = rejected.emplace_back();
        room.id = file;  // the file stands for its unreadable rooms
        room.entry.set_file(file);
        validation.push_back(std::move(error));
      }
      const SubmissionMark mark{submission, next_index};
      accepted += static_cast<int>(rejected.size());
      next_index += static_cast<int>(rejected.size());
      window.Post(executor_, [this, id = *job_id, rejected = std::move(rejected),
                              validation = std::move(validation), mark]() mutable {
        (void)scheduler_->AddRooms(id, std::move(rejected), validation, &mark);
      });
    }
  }
  // A room that does not parse (a string field that is not UTF-8): its own error result, named by
  // its position in the job and what can be read of its id and file.
  auto reject_unparsed = [&](const std::string& bytes) {
    v1::SubmitRoomWire wire;
    (void)wire.ParseFromString(bytes);
    if (!index_error.ok() || (wire.has_index() && wire.index() < next_index)) return;
    if (wire.has_index() && wire.index() > next_index) {
      index_error = absl::InvalidArgumentError(
          absl::StrCat("job '", *job_id, "': a room has index ", wire.index(),
                       " but the next room of the job is ", next_index));
      return;
    }
    if (index_error = past_job_limits(); !index_error.ok()) return;  // counted as any room is
    // Clipped first: a message of any size may be one unparseable room.
    const std::string room_id = ClipForMessage(wire.room().id());
    const std::string file = ClipForMessage(wire.file());
    const bool id_ok = IsUtf8(room_id);
    const bool file_ok = IsUtf8(file);
    const std::string field = !id_ok ? "room.id" : !file_ok ? "file" : "a string field of the room";
    std::vector<EncodedRoom> rejected(1);
    rejected[0].id = id_ok ? room_id : absl::CHexEscape(room_id);
    rejected[0].entry.set_file(file_ok ? file : absl::CHexEscape(file));
    std::vector<absl::Status> validation = {absl::InvalidArgumentError(
        absl::StrCat("room ", next_index, " ('", rejected[0].id, "'",
                     rejected[0].entry.file().empty() ? "" : ", file '", rejected[0].entry.file(),
                     rejected[0].entry.file().empty() ? "" : "'", "): cannot be parsed: ", field,
                     " is not valid UTF-8 (or not a SubmitRoom)"))};
    const SubmissionMark mark{submission, next_index};
    ++accepted;
    ++next_index;
    window.Post(executor_, [this, id = *job_id, rejected = std::move(rejected),
                            validation = std::move(validation), mark]() mutable {
      (void)scheduler_->AddRooms(id, std::move(rejected), validation, &mark);
    });
  };
  // Each message is parsed into an arena, dropped at once when its rooms are encoded.
  grpc::Status stream_status = grpc::Status::OK;
  bool half_closed = false;
  google::protobuf::Arena arena;
  grpc::ByteBuffer buffer;
  // A dataset past max_rooms_per_job: the submission stops, as a stream's would.
  if (!index_error.ok()) stream_status = ToGrpc(index_error);
  while (stream_status.ok()) {
    arena.Reset();
    auto* message = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
    if (!reader->Read(&buffer)) {
      half_closed = !context->IsCancelled();
      if (slot.cancelled_idle()) {
        stream_status =
            grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                         absl::StrCat("job '", *job_id, "': the submission sent nothing for ",
                                      absl::FormatDuration(options_.submission_idle_timeout),
                                      "; it stopped (resume it from room ", next_index, ")"));
      }
      break;
    }
    slot.Touch();
    std::string bytes;
    if (!BufferBytes(buffer, &bytes) || !message->ParseFromString(bytes)) {
      // Parse it again with every room as bytes, and each room on its own.
      auto* wire = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequestWire>(&arena);
      if (!wire->ParseFromString(bytes) || wire->has_options()) {
        stream_status = grpc::Status(
            grpc::StatusCode::INVALID_ARGUMENT,
            absl::StrCat("job '", *job_id, "': the message after room ", next_index,
                         " cannot be parsed; the submission stopped (resume it from room ",
                         next_index, ")"));
        break;
      }
      std::vector<const std::string*> rooms;
      if (wire->item_case() == v1::SubmitJobRequestWire::kRoom) rooms.push_back(&wire->room());
      for (const std::string& r : wire->rooms().rooms()) rooms.push_back(&r);
      for (const std::string* r : rooms) {
        auto* room = google::protobuf::Arena::CreateMessage<v1::SubmitRoom>(&arena);
        if (room->ParseFromString(*r)) {
          add({room});
        } else {
          reject_unparsed(*r);
        }
      }
      if (!index_error.ok()) {
        stream_status = ToGrpc(index_error);
        break;
      }
      continue;
    }
    if (message->has_room()) {
      add({message->mutable_room()});
    } else if (message->has_rooms()) {
      std::vector<v1::SubmitRoom*> rooms;
      rooms.reserve(static_cast<size_t>(message->rooms().rooms_size()));
      for (v1::SubmitRoom& room : *message->mutable_rooms()->mutable_rooms())
        rooms.push_back(&room);
      add(rooms);
    } else {
      stream_status =
          grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                       absl::StrCat("job '", *job_id, "': a message after room ", accepted,
                                    " carries no rooms (options come first, once)"));
      break;
    }
    if (!index_error.ok()) {
      stream_status = ToGrpc(index_error);
      break;
    }
    if (scheduler_->journal_failed()) {
      stream_status = grpc::Status(
          grpc::StatusCode::UNAVAILABLE,
          absl::StrCat("job '", *job_id,
                       "': the coordinator cannot write its journal; the submission stopped "
                       "(resume it from JobStatus.rooms_received once health is SERVING)"));
      break;
    }
  }
  if (!half_closed && stream_status.ok()) {
    stream_status = grpc::Status(grpc::StatusCode::CANCELLED, "SubmitJob: the client went away");
  }
  response->set_rooms_accepted(accepted);
  if (!stream_status.ok()) {
    // Not sealed: the job never ends DONE with part of its rooms. Its rooms so far go on; it
    // ends when the submission is resumed and finished, or cancelled.
    spdlog::warn("coordinator: job '{}': submission ended after {} rooms without a half-close: {}",
                 *job_id, accepted, stream_status.error_message());
    executor_->Post([this, id = *job_id, why = stream_status.error_message(), accepted] {
      scheduler_->SubmissionBroken(id, absl::StrCat("submission ended after ", accepted,
                                                    " rooms without a half-close: ", why));
    });
    return stream_status;
  }
  // A clean half-close: the rooms received form the job.
  absl::Status sealed =
      OnExecutor<absl::Status>(executor_, [&] { return scheduler_->SealJob(*job_id); });
  return ToGrpc(sealed);
}

grpc::Status LayoutServiceImpl::StreamJobEvents(grpc::ServerContext* context,
                                                const v1::StreamJobEventsRequest* request,
                                                grpc::ServerWriter<v1::JobEventBatch>* writer) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  WaitingCallSlot slot(this, principal->name);
  if (!slot.status().ok()) return ToGrpc(slot.status());
  absl::StatusOr<std::shared_ptr<JobEventLog>> log =
      OnExecutor<absl::StatusOr<std::shared_ptr<JobEventLog>>>(executor_, [&] {
        if (absl::Status s = CheckAccess(*principal, request->job_id()); !s.ok()) {
          return absl::StatusOr<std::shared_ptr<JobEventLog>>(s);
        }
        return scheduler_->EventLog(request->job_id());
      });
  if (!log.ok()) return ToGrpc(log.status());
  uint64_t next = std::max<uint64_t>(1, request->from_sequence());
  uint64_t live_sent = 0;
  absl::Time last_live = absl::InfinitePast();
  while (!context->IsCancelled()) {
    bool closed = (*log)->closed();  // read before the events: a closed log has them all
    absl::StatusOr<std::vector<std::shared_ptr<const v1::JobEvent>>> read =
        (*log)->Read(next, kEventsPerRead);
    if (!read.ok()) return ToGrpc(read.status());
    const std::vector<std::shared_ptr<const v1::JobEvent>>& events = *read;
    if (!events.empty()) next = events.back()->sequence() + 1;
    // A read may stop short of the batch where the journal meets the log's tail.
    const bool more = !events.empty() && next <= (*log)->last_sequence();
    if (!WriteEvents(writer, events))
      return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
    if (more) continue;
    if (closed) return grpc::Status::OK;
    const absl::Time now = SteadyNow();
    v1::Progress progress;
    v1::StatsSnapshot stats;
    uint64_t live = (*log)->Live(&progress, &stats);
    if (live != live_sent && now - last_live >= options_.live_interval) {
      v1::JobEventBatch batch;
      *batch.add_events()->mutable_progress() = progress;
      *batch.add_events()->mutable_stats() = std::move(stats);
      if (!writer->Write(batch)) {
        return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
      }
      live_sent = live;
      last_live = now;
    }
    (*log)->Wait(next - 1, live_sent, options_.live_interval);
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
}

grpc::Status LayoutServiceImpl::GetJob(grpc::ServerContext* context,
                                       const v1::GetJobRequest* request, v1::JobStatus* response) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  absl::StatusOr<v1::JobStatus> status = OnExecutor<absl::StatusOr<v1::JobStatus>>(executor_, [&] {
    if (absl::Status s = CheckAccess(*principal, request->job_id()); !s.ok()) {
      return absl::StatusOr<v1::JobStatus>(s);
    }
    return scheduler_->GetJob(request->job_id());
  });
  if (!status.ok()) return ToGrpc(status.status());
  *response = *std::move(status);
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::ListJobs(grpc::ServerContext* context,
                                         const v1::ListJobsRequest* request,
                                         v1::ListJobsResponse* response) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  constexpr int kDefaultPage = 100;
  constexpr int kMaxPage = 1000;
  if (request->page_size() < 0 || request->page_size() > kMaxPage) {
    return ToGrpc(absl::InvalidArgumentError(
        absl::StrCat("page_size: ", request->page_size(), " must be in [0, ", kMaxPage, "]")));
  }
  const size_t page = request->page_size() > 0 ? static_cast<size_t>(request->page_size())
                                               : static_cast<size_t>(kDefaultPage);
  absl::StatusOr<std::vector<v1::JobStatus>> jobs;
  std::string next;
  executor_->RunSync([&] {
    jobs = scheduler_->ListJobs(principal->admin() ? "" : principal->name, request->page_token(),
                                page, &next);
  });
  if (!jobs.ok()) return ToGrpc(jobs.status());
  for (auto& job : *jobs) *response->add_jobs() = std::move(job);
  response->set_next_page_token(std::move(next));
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::CancelJob(grpc::ServerContext* context,
                                          const v1::CancelJobRequest* request,
                                          v1::JobStatus* response) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  absl::StatusOr<v1::JobStatus> status = OnExecutor<absl::StatusOr<v1::JobStatus>>(executor_, [&] {
    if (absl::Status s = CheckAccess(*principal, request->job_id()); !s.ok()) {
      return absl::StatusOr<v1::JobStatus>(s);
    }
    return scheduler_->CancelJob(request->job_id());
  });
  if (!status.ok()) return ToGrpc(status.status());
  *response = *std::move(status);
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::LayoutRoom(grpc::ServerContext* context,
                                           const v1::LayoutRoomRequest* request,
                                           v1::LayoutRoomResponse* response) {
  if (grpc::Status closed = gate_.Check(); !closed.ok()) return closed;
  absl::StatusOr<rpc::Principal> principal = auth_->Authorize(*context, rpc::kClientCalls);
  if (!principal.ok()) return ToGrpc(principal.status());
  WaitingCallSlot slot(this, principal->name);
  if (!slot.status().ok()) return ToGrpc(slot.status());
  v1::SubmitRoom room;
  *room.mutable_room() = request->room();
  absl::Status valid = NormalizeRoom(&room, options_.room);
  if (!valid.ok()) return ToGrpc(valid);
  // The indices a job of at most 1,000 layouts per room has.
  if (request->layout_index() < 0 || request->layout_index() >= 1000) {
    return ToGrpc(absl::InvalidArgumentError(
        absl::StrCat("layout_index: ", request->layout_index(), " must be in [0, 1000)")));
  }

  struct Waiter {
    hl::base::Mutex mu;
    std::optional<v1::RoomResult> result ABSL_GUARDED_BY(mu);
  };
  auto waiter = std::make_shared<Waiter>();
  v1::JobOptions options;
  options.set_seed(request->seed());
  *options.mutable_layout() = request->layout();
  // Layout k alone: its seed is the k-th layout's of a job, without laying out the k before it.
  const int wanted = request->layout_index();
  absl::StatusOr<std::string> job_id = OnExecutor<absl::StatusOr<std::string>>(executor_, [&] {
    absl::StatusOr<std::string> id = scheduler_->CreateEphemeralJob(
        options,
        [waiter](const v1::RoomResult& r) {
          hl::base::MutexLock lock(&waiter->mu);
          waiter->result = r;
        },
        wanted);
    if (!id.ok()) return id;
    absl::Status added = scheduler_->AddRoom(*id, EncodeRoom(&room), absl::OkStatus());
    if (added.ok()) added = scheduler_->SealJob(*id);
    if (!added.ok()) return absl::StatusOr<std::string>(added);
    return id;
  });
  if (!job_id.ok()) return ToGrpc(job_id.status());

  // Wait for the result, the call's deadline or the client's cancellation, in short slices.
  std::optional<v1::RoomResult> result;
  while (true) {
    {
      hl::base::MutexLock lock(&waiter->mu);
      auto has_result = [](Waiter* w)
                            ABSL_NO_THREAD_SAFETY_ANALYSIS { return w->result.has_value(); };
      waiter->mu.AwaitWithTimeout(absl::Condition(+has_result, waiter.get()),
                                  absl::Milliseconds(20));
      if (waiter->result) {
        result = std::move(waiter->result);
        break;
      }
    }
    // No deadline is time_point::max(); compared in chrono, which does not overflow.
    const bool expired = context->deadline() <= std::chrono::system_clock::now();
    if (expired || context->IsCancelled()) {
      executor_->Post([this, id = *job_id] { (void)scheduler_->CancelJob(id); });
      if (expired) {
        return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                            absl::StrCat("room '", room.room().id(), "': deadline exceeded"));
      }
      return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
    }
  }
  if (result->has_error()) return ToGrpc(codec::ErrorInfoToStatus(result->error()));
  *response->mutable_layout() = result->layout();
  response->set_sk_json(result->sk_json());
  return grpc::Status::OK;
}

}  // namespace hl::coordinator
