// Writing and reading a corpus folder: DIR/models.json and DIR/rooms/<room id>.json.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"
#include "core/corpus/corpus.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"

namespace hl::corpus {
namespace {

namespace fs = std::filesystem;

constexpr char kOrigin[] = "hyperlayout-corpus";

absl::Status WriteFile(const fs::path& path, absl::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) return absl::InternalError(absl::StrCat("cannot write '", path.string(), "'"));
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteCorpus(const Corpus& corpus, const std::string& dir) {
  const fs::path root(dir);
  const fs::path rooms_dir = root / "rooms";
  std::error_code ec;
  fs::create_directories(rooms_dir, ec);
  if (ec)
    return absl::InternalError(
        absl::StrCat("cannot create '", rooms_dir.string(), "': ", ec.message()));
  absl::flat_hash_set<std::string> names;
  for (const scene::Room& room : corpus.rooms) {
    const std::string name = absl::StrCat(room.id, ".json");
    if (!names.insert(name).second) {
      return absl::InvalidArgumentError(absl::StrCat("two rooms with id '", room.id, "'"));
    }
    HL_RETURN_IF_ERROR(
        WriteFile(rooms_dir / name, formats::WriteSkDocument({&room, 1}, corpus.catalog, kOrigin)));
  }
  // Remove room files of an earlier, different corpus in the same folder.
  for (const fs::directory_entry& entry : fs::directory_iterator(rooms_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && absl::EndsWith(name, ".json") && !names.contains(name)) {
      fs::remove(entry.path(), ec);
    }
  }
  return WriteFile(root / "models.json", formats::WriteModelCatalog(corpus.catalog));
}

absl::StatusOr<Corpus> ReadCorpus(const std::string& dir) {
  const fs::path root(dir);
  Corpus corpus;
  HL_ASSIGN_OR_RETURN(formats::CatalogReadResult catalog,
                      formats::ReadModelCatalog((root / "models.json").string()));
  corpus.catalog = std::move(catalog.catalog);
  corpus.errors = std::move(catalog.errors);
  const fs::path rooms_dir = root / "rooms";
  std::error_code ec;
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(rooms_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && absl::EndsWith(name, ".json"))
      files.push_back(entry.path().string());
  }
  if (ec)
    return absl::NotFoundError(
        absl::StrCat("cannot list '", rooms_dir.string(), "': ", ec.message()));
  std::sort(files.begin(), files.end());
  for (const std::string& file : files) {
    absl::StatusOr<formats::SkScene> scene = formats::ReadSkFile(file);
    if (!scene.ok()) {
      corpus.errors.push_back(scene.status());
      continue;
    }
    for (auto& room : scene->rooms) {
      if (room.ok()) {
        corpus.rooms.push_back(std::move(room->room));
      } else {
        corpus.errors.push_back(room.status());
      }
    }
  }
  return corpus;
}

}  // namespace hl::corpus
