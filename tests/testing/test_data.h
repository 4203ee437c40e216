// Files the tests read and write: the fixtures under tests/data/ and scratch files.
#pragma once

#include <filesystem>
#include <string>

namespace hl::testing {

// The whole file `relative_path` of tests/data/ (e.g. "front/house_l.json"). A file that cannot
// be read fails the calling test and gives "".
std::string ReadTestData(const std::string& relative_path);

// The whole file, bytes as they are; "" when it cannot be read.
std::string ReadFile(const std::filesystem::path& path);
// Replaces the file with `text`.
void WriteFile(const std::filesystem::path& path, const std::string& text);

}  // namespace hl::testing
