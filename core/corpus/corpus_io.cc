// Writing and reading a corpus folder: DIR/models.json and DIR/rooms/<room id>.json (or
// DIR/rooms.jsonl).
#include <filesystem>
#include <optional>
#include <system_error>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/base/status_macros.h"
#include "core/corpus/corpus.h"
#include "core/formats/catalog_json.h"
#include "core/formats/sk_format.h"
#include "core/formats/sk_lines.h"

namespace hl::corpus {
namespace {

namespace fs = std::filesystem;

constexpr char kOrigin[] = "hyperlayout-corpus";

}  // namespace

absl::Status WriteCorpus(const Corpus& corpus, const std::string& dir, base::Env* env,
                         formats::SkRoomsFormat format) {
  const std::string rooms_dir = dir + "/rooms";
  const std::string jsonl = absl::StrCat(dir, "/", formats::kRoomsJsonLinesFile);
  absl::flat_hash_set<std::string> names;
  for (const scene::Room& room : corpus.rooms) {
    if (!names.insert(absl::StrCat(room.id, ".json")).second) {
      return absl::InvalidArgumentError(absl::StrCat("two rooms with id '", room.id, "'"));
    }
  }
  std::error_code ec;
  if (format == formats::SkRoomsFormat::kJsonLines) {
    HL_RETURN_IF_ERROR(env->CreateDirectories(dir));
    HL_ASSIGN_OR_RETURN(std::unique_ptr<formats::SkLinesWriter> writer,
                        formats::SkLinesWriter::Open(jsonl));
    for (const scene::Room& room : corpus.rooms) {
      HL_RETURN_IF_ERROR(
          writer->Add(formats::WriteSkDocument({&room, 1}, corpus.catalog, kOrigin)));
    }
    HL_RETURN_IF_ERROR(writer->Close());
    names.clear();  // every room file of an earlier corpus goes
  } else {
    HL_RETURN_IF_ERROR(env->CreateDirectories(rooms_dir));
    for (const scene::Room& room : corpus.rooms) {
      HL_RETURN_IF_ERROR(
          env->WriteFileAtomically(absl::StrCat(rooms_dir, "/", room.id, ".json"),
                                   formats::WriteSkDocument({&room, 1}, corpus.catalog, kOrigin)));
    }
    fs::remove(jsonl, ec);
  }
  // Remove room files of an earlier, different corpus in the same folder.
  if (fs::is_directory(rooms_dir, ec)) {
    HL_ASSIGN_OR_RETURN(const std::vector<std::string> files, env->ListJsonFiles(rooms_dir));
    for (const std::string& file : files) {
      if (!names.contains(fs::path(file).filename().string())) fs::remove(file, ec);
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
  auto add = [&corpus](absl::StatusOr<formats::SkScene> scene) {
    if (!scene.ok()) {
      corpus.errors.push_back(scene.status());
      return;
    }
    for (auto& room : scene->rooms) {
      if (room.ok()) {
        corpus.rooms.push_back(std::move(room->room));
      } else {
        corpus.errors.push_back(room.status());
      }
    }
  };
  const std::string jsonl = absl::StrCat(dir, "/", formats::kRoomsJsonLinesFile);
  std::error_code ec;
  if (fs::is_regular_file(jsonl, ec)) {
    HL_ASSIGN_OR_RETURN(std::unique_ptr<formats::SkLineReader> lines,
                        formats::SkLineReader::Open(jsonl, formats::kMaxSkLineBytes));
    while (std::optional<formats::SkLineDocument> document =
               formats::NextSkLineDocument(*lines, formats::kRoomsJsonLinesFile)) {
      if (!document->error.ok()) {
        corpus.errors.push_back(document->error);
        continue;
      }
      add(formats::ParseSkScene(document->text, document->name));
    }
    // A read cut short (an I/O error) is not a smaller corpus: priors learnt from it would be.
    HL_RETURN_IF_ERROR(lines->status());
    return corpus;
  }
  HL_ASSIGN_OR_RETURN(const std::vector<std::string> files, env->ListJsonFiles(dir + "/rooms"));
  for (const std::string& file : files) add(formats::ReadSkFile(file, env));
  return corpus;
}

}  // namespace hl::corpus
