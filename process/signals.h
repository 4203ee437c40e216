// What the long-running subcommands (coordinator, worker, store) share as processes: waiting
// for SIGINT/SIGTERM and announcing the bound port.
#pragma once

#include <string>

#include "absl/status/status.h"

namespace hl::process {

// Blocks SIGINT and SIGTERM in the calling thread and every thread it starts afterwards, so that
// WaitForTerminationSignal receives them, and ignores SIGPIPE: a server meets a peer that closed
// its end as an error on that write, never as its own death. Call first thing in the subcommand.
void BlockTerminationSignals();
// Waits for SIGINT or SIGTERM (blocked with BlockTerminationSignals); returns the signal number.
int WaitForTerminationSignal();

// Prints "<what> listening on <host>:<port>" on stdout (flushed) and, when `port_file` is not
// empty, writes the port number to it atomically (temporary file, then rename).
[[nodiscard]] absl::Status AnnounceListening(const std::string& what, const std::string& listen,
                                             int port, const std::string& port_file);

}  // namespace hl::process
