#include "tests/testing/test_data.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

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
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

}  // namespace hl::testing
