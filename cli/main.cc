// The `hyperlayout` binary: one subcommand per cli/cmd_*.cc (see command.h).
//
// Exit codes: 0 success; 1 an error (a message names what failed); 2 a usage error (the message
// names the bad argument); a command may document others (`layout`, `submit`: 2 when some rooms
// failed).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cli/command.h"
#include "spdlog/spdlog.h"

namespace hl::cli {

std::vector<CommandEntry>& CommandRegistry() {
  static auto* registry = new std::vector<CommandEntry>();
  return *registry;
}

namespace {

constexpr int kUsageError = 2;

// Sets spdlog's level from its name; false for an unknown name.
bool SetLogLevel(const std::string& name) {
  const spdlog::level::level_enum level = spdlog::level::from_str(name);
  // from_str answers "off" for a name it does not know.
  if (level == spdlog::level::off && name != "off") return false;
  spdlog::set_level(level);
  return true;
}

}  // namespace
}  // namespace hl::cli

int main(int argc, char** argv) {
  CLI::App app{"hyperlayout: furniture layouts with hyper-relations, as a gRPC batch cluster",
               "hyperlayout"};
  app.footer(
      "Exit codes: 0 success, 1 error, 2 usage error (or, for layout and submit, some rooms "
      "failed).\nLogging: --log-level or HYPERLAYOUT_LOG_LEVEL (trace, debug, info, warn, error, "
      "off).");
  app.require_subcommand(1);
  app.set_version_flag("--version", "hyperlayout 0.1.0");
  app.fallthrough();  // --log-level may also follow the command
  if (const char* env = std::getenv("HYPERLAYOUT_LOG_LEVEL"); env != nullptr && *env != 0) {
    if (!hl::cli::SetLogLevel(env)) {
      std::fprintf(stderr, "hyperlayout: HYPERLAYOUT_LOG_LEVEL '%s': not a log level\n", env);
      return 2;
    }
  }
  // Set as soon as it is parsed, before the command runs; the flag wins over the variable.
  app.add_option_function<std::string>(
         "--log-level",
         [](const std::string& level) {
           if (!hl::cli::SetLogLevel(level)) {
             throw CLI::ValidationError("--log-level", "'" + level + "' is not a log level");
           }
         },
         "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  int exit_code = 0;
  // spdlog's registry is made here, before any thread: made by the first thread that logs, its
  // construction (inside libspdlog) would race with the others' reads of the level.
  spdlog::default_logger_raw();
  auto& registry = hl::cli::CommandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& entry : registry) entry.setup(app, exit_code);
  // The first argument that is not an option names the command: one that does not exist is named
  // (CLI11 would say only that a subcommand is required).
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') {
      if (std::strcmp(argv[i], "--log-level") == 0) ++i;
      continue;
    }
    const std::string name = argv[i];
    const bool known = std::any_of(registry.begin(), registry.end(),
                                   [&](const auto& e) { return e.name == name; });
    if (!known) {
      std::fprintf(stderr, "hyperlayout: unknown command '%s' (hyperlayout --help lists them)\n",
                   name.c_str());
      return hl::cli::kUsageError;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message naming the argument
    return hl::cli::kUsageError;
  }
  return exit_code;
}
