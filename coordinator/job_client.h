// A client of the coordinator's LayoutService that submits a dataset (or re-attaches to a job),
// receives its events and writes what `hyperlayout layout` writes for the same input: layouts/,
// previews/ and stats.json (core/layout/batch.h pieces, so the files are the same, timing aside).
// Used by `hyperlayout submit` and `hyperlayout run`.
//
// The client reads its input a document at a time (coordinator/job_input.h) while it receives
// results: it holds the documents whose files are not written yet, at most
// JobClientOptions.window_rooms rooms of them, and the submission waits while the window is full.
// A submission resumed after a cut reads the input again from the start, skipping the rooms the
// coordinator has.
//
// The client keeps what it received in <out>/.submit/<job>.events (length-delimited JobEvent
// protos), so a client re-attached after a coordinator restart resumes from the next sequence
// number and still writes files whose rooms arrived in two runs.
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "coordinator/job_input.h"
#include "coordinator/room_intake.h"
#include "core/layout/crowding_stats.h"
#include "core/priors/prior_source.h"
#include "hyperlayout/v1/cluster.pb.h"

namespace hl::coordinator {

struct JobClientOptions {
  hyperlayout::v1::JobOptions job;  // for a new job (job.dataset_path: the server reads the input)
  std::string job_id;               // non-empty: re-attach to this job instead of submitting
  uint64_t from_sequence = 0;       // 0: after the last event saved in out_dir, else from 1
  std::string out_dir;              // empty: write nothing
  // Keep <out_dir>/.submit/<job>.events, so that a later run re-attaches after the last event it
  // saved. Off for a job that cannot outlive this process (embedded mode).
  bool save_events = true;
  bool previews = true;
  // Rooms of the input held at once: read (and sent) but with files not yet written, because a
  // result of theirs has not arrived. A document is held whole (its file is written from it); one
  // larger than the window is held alone. At least twice the job's shard size (the coordinator
  // holds a partial shard until more rooms come); <= 0: no bound.
  int64_t window_rooms = 4096;
  // While the window is full, an empty batch this often keeps the submission from being cut as
  // idle (the coordinator's ServiceOptions.submission_idle_timeout, 2 min by default, must be
  // longer).
  absl::Duration submission_keepalive = absl::Seconds(15);
  // What the run reports as it goes, one callback at a time; each may be empty. on_room and
  // on_progress come on the calling thread, on_notice on it or on the submission's. The client
  // prints nothing itself (cli/job_console shows these to a user).
  std::function<void(const std::string& job_id)> on_job_id;  // as soon as the id is known
  // Each room result once, as it arrives (a re-sent event is not passed again).
  std::function<void(const hyperlayout::v1::JobEvent& event)> on_room;
  // After each batch of events: results received so far, of `total` (of the rooms read so far:
  // the whole input once it is read), in `seconds`.
  std::function<void(int64_t done, int64_t total, double seconds)> on_progress;
  // Something the run goes on after: a retry while the coordinator is away, a submission resumed,
  // a file whose layouts cannot be written back (a record in errors.jsonl too).
  std::function<void(absl::string_view message)> on_notice;
  // While the coordinator is away (UNAVAILABLE: restarting, or its journal cannot be written),
  // the client tries again with backoff for this long since its last progress, resuming the
  // submission after the rooms the coordinator has and the events after the last one received.
  // Zero: the first such error ends the run.
  absl::Duration reconnect_for = absl::ZeroDuration();
};

struct JobClientReport {
  std::string job_id;
  bool finished = false;  // the summary arrived
  hyperlayout::v1::JobSummary summary;
  std::vector<layout::RoomRecord> records;  // every (room, layout) of the dataset, in input order
  int64_t received = 0;  // room results received by this run (not loaded from out_dir)
  uint64_t last_sequence = 0;
  double seconds = 0;
  // The peak of rooms held (JobClientOptions.window_rooms): at most the window, unless one
  // document held more.
  int64_t max_rooms_held = 0;
  // Messages of rooms the submission sent (rooms go up to 64 a message).
  int64_t room_batches_sent = 0;
};

// Runs the job to its summary. A new job gets a client-chosen id (JobOptions.job_id when set),
// passed to on_job_id before the first room is sent. `previews_source` labels previews (catalog
// categories); null writes no previews. Errors: the RPCs' statuses (UNAVAILABLE when the
// coordinator stayed away longer than reconnect_for: re-attach with job_id), I/O errors writing
// outputs.
// `input` is read on a thread of the run's (one pass at a time), then on the calling thread.
[[nodiscard]] absl::StatusOr<JobClientReport> RunJobClient(
    const std::shared_ptr<grpc::Channel>& channel, JobInput& input,
    const priors::PriorSource* previews_source, const JobClientOptions& options);
// The same over a dataset already in memory (MemoryInput).
[[nodiscard]] absl::StatusOr<JobClientReport> RunJobClient(
    const std::shared_ptr<grpc::Channel>& channel, const Dataset& dataset,
    const priors::PriorSource* previews_source, const JobClientOptions& options);

}  // namespace hl::coordinator
