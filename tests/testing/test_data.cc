#include "tests/testing/test_data.h"

#include <gtest/gtest.h>

#include "core/base/env.h"

namespace hl::testing {

namespace fs = std::filesystem;

std::string ReadTestData(const std::string& relative_path) {
  const fs::path path = fs::path(HL_TEST_DATA_DIR) / relative_path;
  if (!fs::is_regular_file(path)) {
    ADD_FAILURE() << "no test data file " << path;
    return "";
  }
  return ReadFile(path);
}

std::string ReadFile(const fs::path& path) {
  return base::Env::Default()->ReadFile(path.string()).value_or("");
}

void WriteFile(const fs::path& path, const std::string& text) {
  const absl::Status written = base::Env::Default()->WriteFileAtomically(path.string(), text);
  if (!written.ok()) ADD_FAILURE() << written;
}

}  // namespace hl::testing
