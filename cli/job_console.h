// How `submit` and `run` show a job client's run to a user: a bar redrawn on stderr (when it is a
// terminal), one line per room result on stdout (--print-events), notices on stderr under the
// command's name. The job client itself prints nothing.
#pragma once

#include <string>

#include "coordinator/job_client.h"

namespace hl::cli {

// Called one callback at a time (the job client serialises them; a notice may come from the
// submission's thread), so it needs no lock of its own.
class JobConsole {
 public:
  // `command` prefixes the notices ("submit: ..."). `bar`: redraw a progress bar on stderr;
  // `print_events`: "room <seq> <room id> <layout index> ok|error" per result on stdout.
  JobConsole(std::string command, bool bar, bool print_events);
  ~JobConsole() { Finish(); }
  JobConsole(const JobConsole&) = delete;
  JobConsole& operator=(const JobConsole&) = delete;

  // Sets `options`' on_room, on_progress and on_notice to this console (which must outlive the
  // run).
  void Attach(coordinator::JobClientOptions& options);
  // Ends the bar's line, so what is printed next starts on a line of its own.
  void Finish();

 private:
  void Room(const hyperlayout::v1::JobEvent& event);
  void Progress(int64_t done, int64_t total, double seconds);
  void Notice(absl::string_view message);

  const std::string command_;
  const bool bar_;
  const bool print_events_;
  bool bar_drawn_ = false;  // the cursor is at the end of a bar
};

}  // namespace hl::cli
