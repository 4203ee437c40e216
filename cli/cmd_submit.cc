// `hyperlayout submit`: sends SK-format rooms to a coordinator (or re-attaches to a job) and writes
// the same files as `hyperlayout layout` as the layouts arrive.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "cli/job_console.h"
#include "cli/transport_flags.h"
#include "coordinator/job_client.h"
#include "coordinator/job_input.h"
#include "rapidjson/stringbuffer.h"
#include "rapidjson/writer.h"
#include "report/report_writer.h"
#include "store/caching_prior_source.h"
#include "store/store_service.h"

namespace hl::cli {
namespace {

struct SubmitFlags {
  std::string coordinator = "127.0.0.1:7070";
  std::string store_addr;
  std::string in;
  std::string out = "out";
  uint64_t seed = 1;
  std::string job;
  std::string job_id;
  double reconnect_s = 300;
  uint64_t from = 0;
  int64_t window_rooms = coordinator::JobClientOptions().window_rooms;
  int layouts_per_room = 1;
  std::string hyper = "wait";
  bool server_side = false;
  bool no_previews = false;
  bool print_events = false;
  bool overwrite = false;
  bool json = false;
  TransportFlags transport;
};

// `submit --json`: the summary line's figures and the job's state as one JSON object.
std::string SummaryJson(const coordinator::JobClientReport& report,
                        const layout::RecordTotals& totals, const std::string& out) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> w(buffer);
  w.StartObject();
  w.Key("job");
  w.String(report.job_id.c_str());
  w.Key("state");
  w.String(hyperlayout::v1::JobState_Name(report.summary.state()).c_str());
  w.Key("room_layouts");
  w.Int(static_cast<int>(report.records.size()));
  w.Key("failed");
  w.Int(static_cast<int>(report.records.size()) - totals.rooms_ok);
  w.Key("objects");
  w.Int(totals.objects);
  w.Key("objects_discarded");
  w.Int(totals.objects_discarded);
  w.Key("received");
  w.Int64(report.received);
  w.Key("hyper_generated");
  w.Int64(report.summary.hyper_generated());
  w.Key("rooms_waited_for_hyper");
  w.Int64(report.summary.rooms_waited_for_hyper());
  w.Key("reassignments");
  w.Int64(report.summary.progress().reassignments());
  w.Key("max_rooms_held");
  w.Int64(report.max_rooms_held);
  w.Key("seconds");
  w.Double(report.seconds);
  w.Key("out");
  w.String(out.c_str());
  w.EndObject();
  return buffer.GetString();
}

int RunSubmit(const SubmitFlags& flags) {
  // Re-attaching to a job goes on writing the folder its first client wrote.
  if (flags.job.empty()) {
    if (absl::Status s = report::PrepareOutDir(flags.out, flags.overwrite); !s.ok()) {
      absl::FPrintF(stderr, "submit: %s\n", s.message());
      return 1;
    }
  }
  // Read a document at a time as the job goes (the client holds at most --window-rooms rooms).
  absl::StatusOr<std::unique_ptr<coordinator::JobInput>> input =
      coordinator::OpenPathInput(flags.in);
  if (!input.ok()) {
    absl::FPrintF(stderr, "submit: %s\n", input.status().ToString());
    return 1;
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  args.SetMaxSendMessageSize(64 << 20);
  absl::StatusOr<rpc::TransportOptions> transport = ClientTransport(flags.transport);
  absl::StatusOr<std::shared_ptr<grpc::Channel>> made =
      transport.ok() ? rpc::MakeChannel(flags.coordinator, *transport, args)
                     : absl::StatusOr<std::shared_ptr<grpc::Channel>>(transport.status());
  if (!made.ok()) {
    absl::FPrintF(stderr, "submit: %s\n", made.status().ToString());
    return 1;
  }
  std::shared_ptr<grpc::Channel> channel = *std::move(made);

  // Previews are labelled with catalog categories from the store the cluster uses.
  std::unique_ptr<store::RemotePriorSource> remote;
  std::unique_ptr<store::CachingPriorSource> cached;
  if (!flags.no_previews) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> store_channel =
        flags.store_addr.empty() ? channel : rpc::MakeChannel(flags.store_addr, *transport);
    absl::StatusOr<std::unique_ptr<store::RemotePriorSource>> connected =
        store_channel.ok()
            ? store::RemotePriorSource::Connect(*store_channel)
            : absl::StatusOr<std::unique_ptr<store::RemotePriorSource>>(store_channel.status());
    if (connected.ok()) {
      remote = *std::move(connected);
      cached = std::make_unique<store::CachingPriorSource>(remote.get());
    } else {
      absl::FPrintF(stderr, "submit: no previews (prior store: %s)\n",
                    connected.status().ToString());
    }
  }

  coordinator::JobClientOptions options;
  options.job.set_seed(flags.seed);
  options.job.set_layouts_per_room(flags.layouts_per_room);
  if (flags.hyper == "fallback") {
    options.job.mutable_layout()->set_hyper(hyperlayout::v1::HYPER_FALLBACK);
  } else if (flags.hyper == "off") {
    options.job.mutable_layout()->set_hyper(hyperlayout::v1::HYPER_OFF);
  } else {
    options.job.mutable_layout()->set_hyper(hyperlayout::v1::HYPER_WAIT);
  }
  if (flags.server_side) options.job.set_dataset_path(flags.in);
  if (!flags.job_id.empty()) options.job.set_job_id(flags.job_id);
  options.job_id = flags.job;
  options.reconnect_for = absl::Seconds(flags.reconnect_s);
  options.from_sequence = flags.from;
  options.out_dir = flags.out;
  options.window_rooms = flags.window_rooms;
  options.previews = !flags.no_previews && cached != nullptr;
  JobConsole console("submit", isatty(STDERR_FILENO) != 0, flags.print_events);
  console.Attach(options);
  // The job id comes first, before any room is sent: a cut submission can always be found again.
  std::FILE* text = flags.json ? stderr : stdout;
  options.on_job_id = [text](const std::string& id) {
    absl::FPrintF(text, "job %s\n", id);
    std::fflush(text);
  };
  absl::StatusOr<coordinator::JobClientReport> report =
      coordinator::RunJobClient(channel, **input, cached.get(), options);
  console.Finish();
  if (!report.ok()) {
    absl::FPrintF(stderr, "submit: %s\n", report.status().ToString());
    return 1;
  }
  const bool cancelled = report->summary.state() == hyperlayout::v1::JOB_CANCELLED;
  if (cancelled) {
    absl::FPrintF(stderr, "submit: job %s was cancelled%s\n", report->job_id,
                  report->summary.message().empty() ? "" : ": " + report->summary.message());
  }
  // The first errors here, every one in errors.jsonl (rooms a cancel left without a result are
  // not errors of their own).
  constexpr int kErrorsShown = 20;
  int failed = 0;
  for (const layout::RoomRecord& r : report->records) {
    if (r.ok || (cancelled && r.error == "no result")) continue;
    if (++failed <= kErrorsShown) absl::FPrintF(stderr, "submit: %s\n", r.error);
  }
  if (failed > kErrorsShown) {
    absl::FPrintF(stderr, "submit: ... and %d more errors (all in %s/errors.jsonl)\n",
                  failed - kErrorsShown, flags.out);
  }
  const layout::RecordTotals totals = layout::Totals(report->records);
  report::IndexPage page;
  page.title = absl::StrCat("hyperlayout job ", report->job_id);
  page.records = report->records;
  page.layouts_per_room = flags.layouts_per_room;
  page.seconds = report->seconds;
  page.previews = options.previews;
  page.summary = absl::StrFormat(
      "Job %s on %s: %d room layouts (%d failed), %d objects discarded, %d hyper-relations "
      "generated, %d reassignments, %.3f s, seed %d.",
      report->job_id, flags.coordinator, report->records.size(),
      report->records.size() - totals.rooms_ok, totals.objects_discarded,
      report->summary.hyper_generated(), report->summary.progress().reassignments(),
      report->seconds, flags.seed);
  if (absl::Status s = report::WriteReport(flags.out, page); !s.ok()) {
    absl::FPrintF(stderr, "submit: %s\n", s.ToString());
    return 1;
  }
  if (flags.json) {
    absl::PrintF("%s\n", SummaryJson(*report, totals, flags.out));
  } else {
    absl::PrintF(
        "submit: job %s: %d room layouts (%d failed), %d objects, %d discarded, %d received, %d "
        "hyper-relations generated (%d rooms waited for them), %d reassignments, %.3f s -> %s\n",
        report->job_id, report->records.size(), report->records.size() - totals.rooms_ok,
        totals.objects, totals.objects_discarded, report->received,
        report->summary.hyper_generated(), report->summary.rooms_waited_for_hyper(),
        report->summary.progress().reassignments(), report->seconds, flags.out);
    absl::PrintF("%s", layout::CrowdingTable(layout::BucketByCrowding(report->records)));
  }
  return totals.rooms_ok == static_cast<int>(report->records.size()) ? 0 : 2;
}

HL_REGISTER_COMMAND("submit", 63, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<SubmitFlags>();
  CLI::App* sub =
      app.add_subcommand("submit", "Lay out SK-format rooms on a cluster and write the results");
  sub->add_option("--coordinator", flags->coordinator, "Coordinator host:port");
  sub->add_option("--store-addr", flags->store_addr,
                  "Prior store for preview labels (default: the coordinator)");
  sub->add_option("--in", flags->in,
                  "SK-format file, folder of files, or JSON-lines file (.jsonl: a document a "
                  "line), read a document at a time")
      ->required();
  sub->add_option("--out", flags->out,
                  "Output directory (index.html, layouts/, previews/, scenes/, stats.json)");
  sub->add_option("--seed", flags->seed, "Job seed");
  sub->add_option("--job", flags->job, "Re-attach to this job instead of submitting");
  sub->add_option("--job-id", flags->job_id,
                  "Id of the new job (default: one chosen by the client, printed first)")
      ->excludes("--job");
  sub->add_option("--reconnect-s", flags->reconnect_s,
                  "While the coordinator is away, keep trying this long since the last progress, "
                  "then resume where it stopped (0: give up at once)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--from", flags->from,
                  "Re-attach from this event sequence number (default: after the last saved)");
  sub->add_option("--window-rooms", flags->window_rooms,
                  "Rooms the client holds at once: read, their output files not yet written "
                  "(default 4096); the submission waits while the window is full")
      ->check(CLI::PositiveNumber);
  sub->add_option("--layouts-per-room", flags->layouts_per_room, "Layouts per room")
      ->check(CLI::PositiveNumber);
  sub->add_option("--hyper", flags->hyper,
                  "Missing hyper-relations: wait (generate), fallback, off")
      ->check(CLI::IsMember({"wait", "fallback", "off"}));
  sub->add_flag("--server-side", flags->server_side,
                "The coordinator reads --in from its own file system");
  sub->add_flag("--no-previews", flags->no_previews,
                "Do not write previews/*.svg and scenes/*.js (the 3D views)");
  sub->add_flag(
      "--overwrite", flags->overwrite,
      "Replace the report in a non-empty --out (refused otherwise; not needed with --job)");
  sub->add_flag("--print-events", flags->print_events, "Print one line per room result");
  sub->add_flag("--json", flags->json,
                "Print the summary as one JSON object on stdout (the job id and messages go to "
                "stderr)");
  AddClientTransportFlags(sub, &flags->transport);
  sub->callback([flags, &exit_code] { exit_code = RunSubmit(*flags); });
});

}  // namespace
}  // namespace hl::cli
