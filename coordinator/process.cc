#include "coordinator/process.h"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace hl::coordinator {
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
  const std::string tmp = port_file + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out) return absl::UnavailableError(absl::StrCat("cannot write '", tmp, "'"));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, port_file, ec);
  if (ec) return absl::UnavailableError(absl::StrCat("cannot rename '", tmp, "': ", ec.message()));
  return absl::OkStatus();
}

}  // namespace hl::coordinator
