// The `hyperlayout` binary: one subcommand per cli/cmd_*.cc (see command.h).
//
// Exit codes: 0 success; 1 an error (a message names what failed); 2 a usage error (the message
// names the bad argument); a command may document others (`layout`, `submit`: 2 when some rooms
// failed).
//
// HYPERLAYOUT_PARSE_ONLY=1 parses and checks the command line exactly as usual and runs nothing
// (exit 0, or 2 for a usage error): deployment manifests and units are checked with it. Nothing
// that runs while parsing may act: option callbacks only set values.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "cli/command.h"
#include "spdlog/spdlog.h"

namespace hl::cli {

std::vector<CommandEntry>& CommandRegistry() {
  static auto* registry = new std::vector<CommandEntry>();
  return *registry;
}

void KeepUntilExit(std::shared_ptr<void> flags) {
  static auto* kept = new std::vector<std::shared_ptr<void>>();
  kept->push_back(std::move(flags));
}

namespace {

constexpr int kUsageError = 2;

// Sets spdlog's level from its name (unless `check_only`); false for an unknown name.
bool SetLogLevel(const std::string& name, bool check_only) {
  const spdlog::level::level_enum level = spdlog::level::from_str(name);
  // from_str answers "off" for a name it does not know.
  if (level == spdlog::level::off && name != "off") return false;
  if (!check_only) spdlog::set_level(level);
  return true;
}

// Replaces the callbacks of every subcommand of `app`, at any depth, with no-ops: parsing and its
// checks stay as they are, nothing runs.
void DisarmCallbacks(CLI::App* app) {
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
    sub->callback([] {});
    sub->parse_complete_callback([] {});
    sub->preparse_callback([](size_t) {});
    DisarmCallbacks(sub);
  }
}

}  // namespace
}  // namespace hl::cli

int main(int argc, char** argv) {
#ifdef NDEBUG
  // Debian's Abseil is built with its lock-order checks on: every Mutex lock then records its
  // place in a process-wide graph (a hash lookup under a global lock). Release builds leave the
  // checks to the debug builds the tests also run.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
#endif
  CLI::App app{"hyperlayout: furniture layouts with hyper-relations, as a gRPC batch cluster",
               "hyperlayout"};
  app.footer(
      "Exit codes: 0 success, 1 error, 2 usage error (or, for layout and submit, some rooms "
      "failed).\nLogging: --log-level or HYPERLAYOUT_LOG_LEVEL (trace, debug, info, warn, error, "
      "off).\nHYPERLAYOUT_PARSE_ONLY=1: parse and check the command line as usual (usage errors "
      "exit 2) but run nothing, and exit 0: checks the command lines of deployment manifests.");
  app.require_subcommand(1);
  app.set_version_flag("--version", "hyperlayout 0.1.0");
  app.fallthrough();  // --log-level may also follow the command
  bool parse_only = false;
  if (const char* env = std::getenv("HYPERLAYOUT_PARSE_ONLY"); env != nullptr && *env != 0) {
    // Anything but 1 or 0 is refused: a check that ran the command by mistake would do harm.
    if (std::strcmp(env, "1") != 0 && std::strcmp(env, "0") != 0) {
      std::fprintf(stderr, "hyperlayout: HYPERLAYOUT_PARSE_ONLY '%s': use 1 (or 0, or unset)\n",
                   env);
      return 2;
    }
    parse_only = std::strcmp(env, "1") == 0;
  }
  if (const char* env = std::getenv("HYPERLAYOUT_LOG_LEVEL"); env != nullptr && *env != 0) {
    if (!hl::cli::SetLogLevel(env, parse_only)) {
      std::fprintf(stderr, "hyperlayout: HYPERLAYOUT_LOG_LEVEL '%s': not a log level\n", env);
      return 2;
    }
  }
  // Set as soon as it is parsed, before the command runs; the flag wins over the variable.
  app.add_option_function<std::string>(
         "--log-level",
         [parse_only](const std::string& level) {
           if (!hl::cli::SetLogLevel(level, parse_only)) {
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
  if (parse_only) hl::cli::DisarmCallbacks(&app);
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
