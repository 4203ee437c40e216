// The `hyperlayout` binary: one subcommand per cli/cmd_*.cc (see command.h).
#include <CLI/CLI.hpp>
#include <algorithm>

#include "cli/command.h"

namespace hl::cli {

std::vector<CommandEntry>& CommandRegistry() {
  static auto* registry = new std::vector<CommandEntry>();
  return *registry;
}

}  // namespace hl::cli

int main(int argc, char** argv) {
  CLI::App app{"hyperlayout: furniture layouts with hyper-relations, as a gRPC batch cluster"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hyperlayout 0.1.0");
  int exit_code = 0;
  auto& registry = hl::cli::CommandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& entry : registry) entry.setup(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}
