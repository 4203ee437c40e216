// Helpers of the CLI end-to-end tests: a scratch folder per test and running the `hyperlayout`
// binary (HL_BINARY) with captured output.
#pragma once

#include <filesystem>
#include <string>

#include "tests/testing/test_data.h"

namespace hl::cli_test {

struct RunResult {
  int exit_code = -1;  // -1 when the process did not exit normally
  std::string out;
  std::string err;
};

using ::hl::testing::ReadFile;
using ::hl::testing::ReadTestData;
using ::hl::testing::WriteFile;

// A fresh, empty folder under the test temp dir named after `name` and the process id, removed
// when the test passes (testing::ScratchDir).
std::filesystem::path FreshDir(const std::string& name);

// Runs `HL_BINARY args` through the shell; stdout and stderr go to files in `scratch` and are
// returned separately.
RunResult RunHyperlayout(const std::string& args, const std::filesystem::path& scratch);

}  // namespace hl::cli_test
