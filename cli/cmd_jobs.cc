// `hyperlayout jobs list|get|cancel`: a coordinator's jobs for people without a gRPC client. A
// client token sees its own jobs, an admin token every job (rpc/auth.h).
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "cli/transport_flags.h"
#include "hyperlayout/v1/cluster.grpc.pb.h"
#include "rpc/status.h"

namespace hl::cli {
namespace {

namespace v1 = ::hyperlayout::v1;

struct JobsFlags {
  std::string coordinator = "127.0.0.1:7070";
  std::string job;
  bool json = false;
  TransportFlags transport;
};

std::string StateName(v1::JobState state) {
  switch (state) {
    case v1::JOB_RECEIVING:
      return "receiving";
    case v1::JOB_RUNNING:
      return "running";
    case v1::JOB_DONE:
      return "done";
    case v1::JOB_CANCELLED:
      return "cancelled";
    case v1::JOB_FAILED:
      return "failed";
    default:
      return "unknown";
  }
}

std::string Json(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

void PrintJob(const v1::JobStatus& job) {
  absl::PrintF("%-24s %-10s %8d %8d %8d  %s\n", job.job_id(), StateName(job.state()),
               job.rooms_received(), job.progress().units_done(), job.progress().units_failed(),
               job.owner());
}

// Runs `call` against the coordinator; prints the error and returns 1 when it fails.
int WithStub(const JobsFlags& flags, const char* what,
             const std::function<grpc::Status(v1::LayoutService::Stub&)>& call) {
  absl::StatusOr<rpc::TransportOptions> transport = ClientTransport(flags.transport);
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
      transport.ok() ? rpc::MakeChannel(flags.coordinator, *transport)
                     : absl::StatusOr<std::shared_ptr<grpc::Channel>>(transport.status());
  if (!channel.ok()) {
    absl::FPrintF(stderr, "jobs %s: %s\n", what, channel.status().ToString());
    return 1;
  }
  auto stub = v1::LayoutService::NewStub(*channel);
  const grpc::Status status = call(*stub);
  if (!status.ok()) {
    absl::FPrintF(stderr, "jobs %s: %s\n", what, rpc::FromGrpcStatus(status).ToString());
    return 1;
  }
  return 0;
}

int RunList(const JobsFlags& flags) {
  return WithStub(flags, "list", [&](v1::LayoutService::Stub& stub) {
    std::vector<v1::JobStatus> jobs;
    v1::ListJobsRequest request;
    request.set_page_size(1000);
    do {  // every page
      grpc::ClientContext context;
      rpc::SetDeadline(context, absl::Seconds(30));
      v1::ListJobsResponse response;
      grpc::Status s = stub.ListJobs(&context, request, &response);
      if (!s.ok()) return s;
      for (auto& job : *response.mutable_jobs()) jobs.push_back(std::move(job));
      request.set_page_token(response.next_page_token());
    } while (!request.page_token().empty());
    if (flags.json) {
      for (const auto& job : jobs) absl::PrintF("%s\n", Json(job));
    } else {
      absl::PrintF("%-24s %-10s %8s %8s %8s  %s\n", "JOB", "STATE", "ROOMS", "DONE", "FAILED",
                   "OWNER");
      for (const auto& job : jobs) PrintJob(job);
    }
    return grpc::Status::OK;
  });
}

int RunGetOrCancel(const JobsFlags& flags, bool cancel) {
  return WithStub(flags, cancel ? "cancel" : "get", [&](v1::LayoutService::Stub& stub) {
    grpc::ClientContext context;
    rpc::SetDeadline(context, absl::Seconds(30));
    v1::JobStatus job;
    grpc::Status s;
    if (cancel) {
      v1::CancelJobRequest request;
      request.set_job_id(flags.job);
      s = stub.CancelJob(&context, request, &job);
    } else {
      v1::GetJobRequest request;
      request.set_job_id(flags.job);
      s = stub.GetJob(&context, request, &job);
    }
    if (!s.ok()) return s;
    if (flags.json) {
      absl::PrintF("%s\n", Json(job));
    } else {
      PrintJob(job);
      if (!job.message().empty()) absl::PrintF("  %s\n", job.message());
    }
    return grpc::Status::OK;
  });
}

HL_REGISTER_COMMAND("jobs", 64, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<JobsFlags>();
  CLI::App* jobs = app.add_subcommand("jobs", "List, show or cancel a coordinator's jobs");
  jobs->require_subcommand(1);
  auto common = [flags](CLI::App* sub) {
    sub->add_option("--coordinator", flags->coordinator, "Coordinator host:port");
    sub->add_flag("--json", flags->json, "One JSON object per job");
    AddClientTransportFlags(sub, &flags->transport);
  };
  CLI::App* list = jobs->add_subcommand("list", "Jobs you may see, oldest first");
  common(list);
  list->callback([flags, &exit_code] { exit_code = RunList(*flags); });
  CLI::App* get = jobs->add_subcommand("get", "One job's state and progress");
  get->add_option("job", flags->job, "Job id")->required();
  common(get);
  get->callback([flags, &exit_code] { exit_code = RunGetOrCancel(*flags, false); });
  CLI::App* cancel = jobs->add_subcommand("cancel", "Cancel a job (its rooms get no more layouts)");
  cancel->add_option("job", flags->job, "Job id")->required();
  common(cancel);
  cancel->callback([flags, &exit_code] { exit_code = RunGetOrCancel(*flags, true); });
});

}  // namespace
}  // namespace hl::cli
