// Writing and reading a corpus folder: DIR/models.json and DIR/rooms/<room id>.json.
#include <filesystem>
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

}  // namespace

absl::Status WriteCorpus(const Corpus& corpus, const std::string& dir, base::Env* env) {
  const std::string rooms_dir = dir + "/rooms";
  HL_RETURN_IF_ERROR(env->CreateDirectories(rooms_dir));
  absl::flat_hash_set<std::string> names;
  for (const scene::Room& room : corpus.rooms) {
    const std::string name = absl::StrCat(room.id, ".json");
    if (!names.insert(name).second) {
      return absl::InvalidArgumentError(absl::StrCat("two rooms with id '", room.id, "'"));
    }
    HL_RETURN_IF_ERROR(
        env->WriteFileAtomically(absl::StrCat(rooms_dir, "/", name),
                                 formats::WriteSkDocument({&room, 1}, corpus.catalog, kOrigin)));
  }
  // Remove room files of an earlier, different corpus in the same folder.
  HL_ASSIGN_OR_RETURN(const std::vector<std::string> files, env->ListJsonFiles(rooms_dir));
  for (const std::string& file : files) {
    if (!names.contains(fs::path(file).filename().string())) {
      std::error_code ec;
      fs::remove(file, ec);
    }
  }
  return env->WriteFileAtomically(dir + "/models.json", formats::WriteModelCatalog(corpus.catalog));
}

absl::StatusOr<Corpus> ReadCorpus(const std::string& dir, base::Env* env) {
  Corpus corpus;
  HL_ASSIGN_OR_RETURN(formats::CatalogReadResult catalog,
                      formats::ReadModelCatalog(dir + "/models.json", env));
  corpus.catalog = std::move(catalog.catalog);
  corpus.errors = std::move(catalog.errors);
  HL_ASSIGN_OR_RETURN(const std::vector<std::string> files, env->ListJsonFiles(dir + "/rooms"));
  for (const std::string& file : files) {
    absl::StatusOr<formats::SkScene> scene = formats::ReadSkFile(file, env);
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
