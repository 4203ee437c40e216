// Subcommand registry of the `hyperlayout` binary. Each cli/cmd_*.cc registers its subcommands with
// a static HL_REGISTER_COMMAND; main() builds the CLI11 app from the registry. Flags are parsed
// here, in cli/, and nowhere else.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hl::cli {

// Adds one subcommand to `app`. The callback it sets on the subcommand returns the process exit
// code through `exit_code`.
using CommandSetup = std::function<void(CLI::App& app, int& exit_code)>;

struct CommandEntry {
  std::string name;
  int order;  // position in --help
  CommandSetup setup;
};

std::vector<CommandEntry>& CommandRegistry();

// Keeps `flags` alive until the process exits.
void KeepUntilExit(std::shared_ptr<void> flags);

// A command's flags struct, with its defaults. The command's options write into it while CLI11
// parses, so its callback must not be its only owner: parse-only mode (main.cc) replaces every
// callback before parsing.
template <class Flags>
std::shared_ptr<Flags> NewCommandFlags() {
  auto flags = std::make_shared<Flags>();
  KeepUntilExit(flags);
  return flags;
}

struct CommandRegistrar {
  CommandRegistrar(std::string name, int order, CommandSetup setup) {
    CommandRegistry().push_back({std::move(name), order, std::move(setup)});
  }
};

#define HL_INTERNAL_CLI_CONCAT2(a, b) a##b
#define HL_INTERNAL_CLI_CONCAT(a, b) HL_INTERNAL_CLI_CONCAT2(a, b)
#define HL_REGISTER_COMMAND(name, order, setup)                                                 \
  static ::hl::cli::CommandRegistrar HL_INTERNAL_CLI_CONCAT(hl_command_, __LINE__)(name, order, \
                                                                                   setup)

}  // namespace hl::cli
