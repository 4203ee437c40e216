// The coordinator's gRPC services: thin adapters that convert protos and post to the scheduler's
// executor. Each handler runs on a gRPC thread; the scheduling state is only touched through the
// executor.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "coordinator/room_intake.h"
#include "coordinator/scheduler.h"
#include "coordinator/serial_executor.h"
#include "core/base/mutex.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "hyperlayout/v1/worker.grpc.pb.h"
#include "rpc/auth.h"

namespace hl::coordinator {

namespace v1 = ::hyperlayout::v1;

// Limits of the client API; each is a flag of `hyperlayout coordinator`.
struct ServiceOptions {
  RoomLimits room;                                  // per submitted room (INVALID_ARGUMENT or
                                                    // RESOURCE_EXHAUSTED above them)
  absl::Duration live_interval = absl::Seconds(1);  // progress/stats events on event streams
  int max_rooms_per_job = 1000000;                  // RESOURCE_EXHAUSTED beyond
  // Room layouts (rooms x layouts_per_room) of a job, RESOURCE_EXHAUSTED beyond: each is a unit
  // the coordinator tracks, and a room refused at once has that many results at once.
  int64_t max_layouts_per_job = 10000000;
  int max_active_jobs = 64;       // receiving or running jobs per principal (RESOURCE_EXHAUSTED)
  int max_open_submissions = 32;  // SubmitJob streams open at once per principal
  // StreamJobEvents streams and LayoutRoom calls open at once per principal: each holds a server
  // thread while it waits (RESOURCE_EXHAUSTED past them).
  int max_waiting_calls = 64;
  // A submission stream that sends nothing for this long is cancelled (its job stays resumable).
  absl::Duration submission_idle_timeout = absl::Minutes(2);
  formats::DatasetConfinement datasets;  // where JobOptions.dataset_path may point
};

// The coordinator listens before its journal is recovered, so that health answers at once; until
// then every call is refused with this UNAVAILABLE (clients and workers try again). Open when
// `recovered` is null or true.
class RecoveryGate {
 public:
  void set(const std::atomic<bool>* recovered) { recovered_ = recovered; }
  // OK, or UNAVAILABLE "the coordinator is recovering its journal".
  grpc::Status Check() const;

 private:
  const std::atomic<bool>* recovered_ = nullptr;
};

// The client API (cluster.proto LayoutService). Thread-safe.
class LayoutServiceImpl final : public v1::LayoutService::Service {
 public:
  // `scheduler` is only used on `executor`; both outlive the service. Every call is checked by
  // `auth`: clients and admin only; a client sees its own jobs, admin every job.
  LayoutServiceImpl(Scheduler* scheduler, SerialExecutor* executor, ServiceOptions options,
                    std::shared_ptr<const rpc::Authenticator> auth);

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

  // Cancels submission streams idle for longer than the timeout (called by the coordinator's
  // timer).
  void CancelIdleSubmissions();
  // Calls wait for `recovered` (see RecoveryGate); set before the server starts.
  void set_recovered(const std::atomic<bool>* recovered) { gate_.set(recovered); }

 private:
  // An open SubmitJob stream, from its first moment (before it sent anything).
  struct OpenSubmission {
    grpc::ServerContext* context;
    std::string principal;
    absl::Time last_activity;
    bool cancelled_idle = false;
  };
  class SubmissionSlot;
  class WaitingCallSlot;
  // The job `job_id` as `principal` may see it: NotFound for another principal's job.
  absl::Status CheckAccess(const rpc::Principal& principal, const std::string& job_id) const;

  Scheduler* const scheduler_;
  SerialExecutor* const executor_;
  const ServiceOptions options_;
  const std::shared_ptr<const rpc::Authenticator> auth_;
  RecoveryGate gate_;
  hl::base::Mutex submissions_mu_;
  uint64_t next_submission_ ABSL_GUARDED_BY(submissions_mu_) = 1;
  absl::flat_hash_map<uint64_t, OpenSubmission> submissions_ ABSL_GUARDED_BY(submissions_mu_);
  absl::flat_hash_map<std::string, int> submissions_per_principal_ ABSL_GUARDED_BY(submissions_mu_);
  absl::flat_hash_map<std::string, int> waiting_calls_per_principal_
      ABSL_GUARDED_BY(submissions_mu_);
};

// The worker protocol (worker.proto WorkerService). Thread-safe.
class WorkerServiceImpl final : public v1::WorkerService::Service {
 public:
  // Only the worker role opens the stream, with a verified client certificate when the server
  // has a client CA.
  WorkerServiceImpl(Scheduler* scheduler, SerialExecutor* executor,
                    std::shared_ptr<const rpc::Authenticator> auth)
      : scheduler_(scheduler), executor_(executor), auth_(std::move(auth)) {}

  grpc::Status Connect(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::CoordinatorMessage, v1::WorkerMessage>* stream) override;
  // Streams wait for `recovered` (see RecoveryGate); set before the server starts.
  void set_recovered(const std::atomic<bool>* recovered) { gate_.set(recovered); }

 private:
  Scheduler* const scheduler_;
  SerialExecutor* const executor_;
  const std::shared_ptr<const rpc::Authenticator> auth_;
  RecoveryGate gate_;
  std::atomic<WorkerId> next_id_{1};
};

// absl -> grpc status, codes 1:1.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace hl::coordinator
