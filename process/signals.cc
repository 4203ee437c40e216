#include "process/signals.h"

#include <csignal>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/base/env.h"

namespace hl::process {
namespace {

sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

void BlockTerminationSignals() {
  sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

int WaitForTerminationSignal() {
  sigset_t set = TerminationSignals();
  int signal = 0;
  sigwait(&set, &signal);
  return signal;
}

absl::Status AnnounceListening(const std::string& what, const std::string& listen, int port,
                               const std::string& port_file) {
  std::string host = listen.substr(0, listen.rfind(':'));
  absl::PrintF("%s listening on %s:%d\n", what, host, port);
  std::fflush(stdout);
  if (port_file.empty()) return absl::OkStatus();
  return base::Env::Default()->WriteFileAtomically(port_file, absl::StrCat(port, "\n"));
}

}  // namespace hl::process
