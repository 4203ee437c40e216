#include "cli/job_console.h"

#include <cstdio>
#include <utility>

#include "absl/strings/str_format.h"

namespace hl::cli {

JobConsole::JobConsole(std::string command, bool bar, bool print_events)
    : command_(std::move(command)), bar_(bar), print_events_(print_events) {}

void JobConsole::Attach(coordinator::JobClientOptions& options) {
  if (print_events_) {
    options.on_room = [this](const hyperlayout::v1::JobEvent& event) { Room(event); };
  }
  if (bar_) {
    options.on_progress = [this](int64_t done, int64_t total, double seconds) {
      Progress(done, total, seconds);
    };
  }
  options.on_notice = [this](absl::string_view message) { Notice(message); };
}

void JobConsole::Finish() {
  if (!bar_drawn_) return;
  absl::FPrintF(stderr, "\n");
  bar_drawn_ = false;
}

void JobConsole::Room(const hyperlayout::v1::JobEvent& event) {
  absl::PrintF("room %d %s %d %s\n", event.sequence(), event.room().room_id(),
               event.room().layout_index(), event.room().has_error() ? "error" : "ok");
  std::fflush(stdout);
}

void JobConsole::Progress(int64_t done, int64_t total, double seconds) {
  constexpr int kWidth = 40;
  const double share = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  std::string bar(static_cast<size_t>(share * kWidth), '#');
  bar.resize(kWidth, ' ');
  absl::FPrintF(stderr, "\r[%s] %d/%d rooms  %.1f rooms/s ", bar, done, total,
                seconds > 0 ? static_cast<double>(done) / seconds : 0.0);
  bar_drawn_ = true;
}

void JobConsole::Notice(absl::string_view message) {
  Finish();
  absl::FPrintF(stderr, "%s: %s\n", command_, message);
}

}  // namespace hl::cli
