#include "report/report_writer.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "core/base/env.h"
#include "report/assets.h"

namespace hl::report {
namespace {

namespace fs = std::filesystem;

absl::Status WriteFile(const fs::path& path, absl::string_view text) {
  base::Env& env = *base::Env::Default();
  if (absl::Status s = env.CreateDirectories(path.parent_path().string()); !s.ok()) return s;
  return env.WriteFileAtomically(path.string(), text);
}

}  // namespace

absl::Status PrepareOutDir(const std::string& out_dir, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return absl::OkStatus();
  if (!fs::is_directory(out_dir, ec)) {
    return absl::FailedPreconditionError(
        absl::StrCat("output folder '", out_dir, "' exists and is not a folder"));
  }
  if (fs::is_empty(out_dir, ec)) return absl::OkStatus();
  if (!overwrite) {
    return absl::FailedPreconditionError(absl::StrCat(
        "output folder '", out_dir,
        "' is not empty: choose another --out, or pass --overwrite to replace its report"));
  }
  for (const char* name : kRunOutputs) {
    const fs::path path = fs::path(out_dir) / name;
    fs::remove_all(path, ec);
    if (ec) {
      return absl::UnavailableError(
          absl::StrCat("cannot remove '", path.string(), "': ", ec.message()));
    }
  }
  return absl::OkStatus();
}

absl::Status WriteReport(const std::string& out_dir, const IndexPage& page) {
  for (const Asset& asset : Assets()) {
    if (absl::Status s = WriteFile(fs::path(out_dir) / std::string(asset.path), asset.content);
        !s.ok()) {
      return s;
    }
  }
  return WriteFile(fs::path(out_dir) / "index.html", IndexHtml(page));
}

}  // namespace hl::report
