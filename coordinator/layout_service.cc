#include <google/protobuf/arena.h>

#include <chrono>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "coordinator/room_intake.h"
#include "coordinator/services.h"
#include "core/base/mutex.h"
#include "worker/codec.h"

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

}  // namespace

grpc::Status LayoutServiceImpl::SubmitJob(grpc::ServerContext* context,
                                          grpc::ServerReader<v1::SubmitJobRequest>* reader,
                                          v1::SubmitJobResponse* response) {
  v1::SubmitJobRequest request;
  if (!reader->Read(&request)) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "SubmitJob: the stream carried no options");
  }
  if (!request.has_options()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "SubmitJob: the first message must carry the job's options");
  }
  const v1::JobOptions options = request.options();
  // A server-side dataset is read before the job exists, so a bad path creates no job.
  std::vector<v1::SubmitRoom> dataset_rooms;
  if (!options.dataset_path().empty()) {
    absl::StatusOr<Dataset> dataset = ReadDataset(options.dataset_path());
    if (!dataset.ok()) return ToGrpc(dataset.status());
    dataset_rooms = DatasetRooms(*dataset, options.include_sk_json());
  }
  absl::StatusOr<std::string> job_id = OnExecutor<absl::StatusOr<std::string>>(
      executor_, [&] { return scheduler_->CreateJob(options); });
  if (!job_id.ok()) return ToGrpc(job_id.status());
  response->set_job_id(*job_id);
  // Rooms are validated and encoded here, on the stream's thread, and handed to the scheduler one
  // message at a time (a batch costs one trip through the executor).
  int accepted = 0;
  auto add = [&](absl::Span<v1::SubmitRoom* const> rooms) {
    if (rooms.empty()) return;
    std::vector<EncodedRoom> encoded;
    std::vector<absl::Status> validation;
    encoded.reserve(rooms.size());
    validation.reserve(rooms.size());
    for (v1::SubmitRoom* room : rooms) {
      validation.push_back(NormalizeRoom(room, options_.max_room_bytes));
      if (validation.back().ok()) {
        encoded.push_back(EncodeRoom(room));
      } else {  // only its error result is ever made: the (maybe huge) payload is not kept
        EncodedRoom& rejected = encoded.emplace_back();
        rejected.id = room->room().id();
        rejected.entry.set_file(room->file());
      }
    }
    accepted += static_cast<int>(rooms.size());
    executor_->Post([this, id = *job_id, encoded = std::move(encoded),
                     validation = std::move(validation)]() mutable {
      for (size_t i = 0; i < encoded.size(); ++i) {
        // NotFound/FailedPrecondition only after a cancel: the rooms are dropped with the job.
        if (!scheduler_->AddRoom(id, std::move(encoded[i]), validation[i]).ok()) break;
      }
    });
  };
  constexpr size_t kDatasetBatch = 64;
  for (size_t i = 0; i < dataset_rooms.size(); i += kDatasetBatch) {
    std::vector<v1::SubmitRoom*> batch;
    for (size_t j = i; j < std::min(dataset_rooms.size(), i + kDatasetBatch); ++j) {
      batch.push_back(&dataset_rooms[j]);
    }
    add(batch);
  }
  // Each message is parsed into an arena, dropped at once when its rooms are encoded.
  grpc::Status stream_status = grpc::Status::OK;
  google::protobuf::Arena arena;
  while (true) {
    arena.Reset();
    auto* message = google::protobuf::Arena::CreateMessage<v1::SubmitJobRequest>(&arena);
    if (!reader->Read(message)) break;
    if (message->has_room()) {
      add({message->mutable_room()});
    } else if (message->has_rooms()) {
      std::vector<v1::SubmitRoom*> rooms;
      rooms.reserve(static_cast<size_t>(message->rooms().rooms_size()));
      for (v1::SubmitRoom& room : *message->mutable_rooms()->mutable_rooms()) rooms.push_back(&room);
      add(rooms);
    } else {
      stream_status =
          grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                       absl::StrCat("job '", *job_id, "': a message after room ", accepted,
                                    " carries no rooms (options come first, once)"));
      break;
    }
  }
  if (context->IsCancelled() && stream_status.ok()) {
    stream_status = grpc::Status(grpc::StatusCode::CANCELLED, "SubmitJob: the client went away");
  }
  // The rooms received so far form the job either way: they go on.
  absl::Status sealed =
      OnExecutor<absl::Status>(executor_, [&] { return scheduler_->SealJob(*job_id); });
  response->set_rooms_accepted(accepted);
  if (!stream_status.ok()) return stream_status;
  return ToGrpc(sealed);
}

grpc::Status LayoutServiceImpl::StreamJobEvents(grpc::ServerContext* context,
                                                const v1::StreamJobEventsRequest* request,
                                                grpc::ServerWriter<v1::JobEventBatch>* writer) {
  absl::StatusOr<std::shared_ptr<JobEventLog>> log =
      OnExecutor<absl::StatusOr<std::shared_ptr<JobEventLog>>>(
          executor_, [&] { return scheduler_->EventLog(request->job_id()); });
  if (!log.ok()) return ToGrpc(log.status());
  uint64_t next = std::max<uint64_t>(1, request->from_sequence());
  uint64_t live_sent = 0;
  absl::Time last_live = absl::InfinitePast();
  while (!context->IsCancelled()) {
    bool closed = (*log)->closed();  // read before the events: a closed log has them all
    const std::vector<std::shared_ptr<const v1::JobEvent>> events =
        (*log)->Read(next, kEventsPerRead);
    const bool more = events.size() == kEventsPerRead;
    if (!events.empty()) next = events.back()->sequence() + 1;
    if (!WriteEvents(writer, events))
      return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
    if (more) continue;
    if (closed) return grpc::Status::OK;
    const absl::Time now = absl::Now();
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

grpc::Status LayoutServiceImpl::GetJob(grpc::ServerContext*, const v1::GetJobRequest* request,
                                       v1::JobStatus* response) {
  absl::StatusOr<v1::JobStatus> status = OnExecutor<absl::StatusOr<v1::JobStatus>>(
      executor_, [&] { return scheduler_->GetJob(request->job_id()); });
  if (!status.ok()) return ToGrpc(status.status());
  *response = *std::move(status);
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::ListJobs(grpc::ServerContext*, const v1::ListJobsRequest*,
                                         v1::ListJobsResponse* response) {
  std::vector<v1::JobStatus> jobs;
  executor_->RunSync([&] { jobs = scheduler_->ListJobs(); });
  for (auto& job : jobs) *response->add_jobs() = std::move(job);
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::CancelJob(grpc::ServerContext*, const v1::CancelJobRequest* request,
                                          v1::JobStatus* response) {
  absl::StatusOr<v1::JobStatus> status = OnExecutor<absl::StatusOr<v1::JobStatus>>(
      executor_, [&] { return scheduler_->CancelJob(request->job_id()); });
  if (!status.ok()) return ToGrpc(status.status());
  *response = *std::move(status);
  return grpc::Status::OK;
}

grpc::Status LayoutServiceImpl::LayoutRoom(grpc::ServerContext* context,
                                           const v1::LayoutRoomRequest* request,
                                           v1::LayoutRoomResponse* response) {
  v1::SubmitRoom room;
  *room.mutable_room() = request->room();
  absl::Status valid = NormalizeRoom(&room, options_.max_room_bytes);
  if (!valid.ok()) return ToGrpc(valid);
  // layouts_per_room = layout_index + 1 must be a valid job option (and must not overflow).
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
  options.set_layouts_per_room(request->layout_index() + 1);
  *options.mutable_layout() = request->layout();
  const int wanted = request->layout_index();
  absl::StatusOr<std::string> job_id = OnExecutor<absl::StatusOr<std::string>>(executor_, [&] {
    absl::StatusOr<std::string> id =
        scheduler_->CreateEphemeralJob(options, [waiter, wanted](const v1::RoomResult& r) {
          if (r.layout_index() != wanted) return;
          hl::base::MutexLock lock(&waiter->mu);
          waiter->result = r;
        });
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
  if (result->has_error()) return ToGrpc(worker::ErrorInfoToStatus(result->error()));
  // Units of lower layout indices of this ephemeral job are not needed: cancel the remainder.
  if (wanted > 0) executor_->Post([this, id = *job_id] { (void)scheduler_->CancelJob(id); });
  *response->mutable_layout() = result->layout();
  response->set_sk_json(result->sk_json());
  return grpc::Status::OK;
}

}  // namespace hl::coordinator
