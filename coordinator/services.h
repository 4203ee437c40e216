// The coordinator's gRPC services: thin adapters that convert protos and post to the scheduler's
// executor. Each handler runs on a gRPC thread; the scheduling state is only touched through the
// executor.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>

#include "coordinator/scheduler.h"
#include "coordinator/serial_executor.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "hyperlayout/v1/worker.grpc.pb.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

struct ServiceOptions {
  size_t max_room_bytes = size_t{4} << 20;          // larger rooms get RESOURCE_EXHAUSTED. [bytes]
  absl::Duration live_interval = absl::Seconds(1);  // progress/stats events on event streams
};

// The client API (cluster.proto LayoutService). Thread-safe.
class LayoutServiceImpl final : public v1::LayoutService::Service {
 public:
  // `scheduler` is only used on `executor`; both outlive the service.
  LayoutServiceImpl(Scheduler* scheduler, SerialExecutor* executor, ServiceOptions options);

  // Not called: SubmitJob is served by SubmitJobStream (see the constructor).
  grpc::Status SubmitJob(grpc::ServerContext* context,
                         grpc::ServerReader<v1::SubmitJobRequest>* reader,
                         v1::SubmitJobResponse* response) override;
  // SubmitJob over raw messages: a clean half-close seals the job; a broken or cancelled stream
  // leaves it unsealed (never DONE with part of its rooms); a room that does not parse (invalid
  // UTF-8 in a string field) is that room's INVALID_ARGUMENT.
  grpc::Status SubmitJobStream(grpc::ServerContext* context,
                               grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>* stream,
                               v1::SubmitJobResponse* response);
  grpc::Status StreamJobEvents(grpc::ServerContext* context,
                               const v1::StreamJobEventsRequest* request,
                               grpc::ServerWriter<v1::JobEventBatch>* writer) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::JobStatus* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                         v1::JobStatus* response) override;
  grpc::Status LayoutRoom(grpc::ServerContext* context, const v1::LayoutRoomRequest* request,
                          v1::LayoutRoomResponse* response) override;

 private:
  Scheduler* const scheduler_;
  SerialExecutor* const executor_;
  const ServiceOptions options_;
};

// The worker protocol (worker.proto WorkerService). Thread-safe.
class WorkerServiceImpl final : public v1::WorkerService::Service {
 public:
  WorkerServiceImpl(Scheduler* scheduler, SerialExecutor* executor)
      : scheduler_(scheduler), executor_(executor) {}

  grpc::Status Connect(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* stream) override;

 private:
  Scheduler* const scheduler_;
  SerialExecutor* const executor_;
  std::atomic<WorkerId> next_id_{1};
};

// absl -> grpc status, codes 1:1.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace hl::coordinator
