#include "tests/cli/cli_test_helpers.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "gtest/gtest.h"
#include "tests/testing/scratch_dirs.h"

namespace hl::cli_test {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) { return hl::testing::ScratchDir("hl_cli_" + name); }

RunResult RunHyperlayout(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string command =
      std::string(HL_BINARY) + " " + args + " > " + out.string() + " 2> " + err.string();
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFile(out);
  result.err = ReadFile(err);
  return result;
}

}  // namespace hl::cli_test
