// Helpers of the CLI end-to-end tests: a scratch folder per test and running the `hyperlayout`
// binary (HL_BINARY) with captured output.
#pragma once

#include <filesystem>
#include <string>

namespace hl::cli_test {

struct RunResult {
  int exit_code = -1;  // -1 when the process did not exit normally
  std::string out;
  std::string err;
};

// The whole file; empty when it cannot be read.
std::string ReadFile(const std::filesystem::path& path);
void WriteFile(const std::filesystem::path& path, const std::string& text);

// A fresh, empty folder under the test temp dir named after `name` and the process id.
std::filesystem::path FreshDir(const std::string& name);

// Runs `HL_BINARY args` through the shell; stdout and stderr go to files in `scratch` and are
// returned separately.
RunResult RunHyperlayout(const std::string& args, const std::filesystem::path& scratch);

}  // namespace hl::cli_test
