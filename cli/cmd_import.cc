// `hyperlayout import-front`: converts 3D-FRONT house JSON files into a corpus folder of the form
// `hyperlayout corpus` writes (DIR/rooms/<house file name> in SK-format, one file per house with
// its usable rooms, or with --format jsonl DIR/rooms.jsonl with one such document per line, and
// DIR/models.json), so real data goes through `learn --corpus DIR` and `layout --in DIR/rooms`.
// Room and object ids are the dataset's (room instanceid, child instanceid), unique within a house.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "cli/rooms_format.h"
#include "core/formats/catalog_json.h"
#include "core/formats/front_house.h"
#include "core/formats/sk_format.h"
#include "core/formats/sk_lines.h"

namespace hl::cli {
namespace {

namespace fs = std::filesystem;

struct ImportFlags {
  std::string house;
  std::string model_info;
  std::string out;
  formats::FrontOptions options;
  formats::SkRoomsFormat format = formats::SkRoomsFormat::kFiles;
};

// Exit codes: 0 every house and room converted (rooms the filters skip are not errors), 2 some
// file, room or furniture model was rejected (the rest is written), 1 nothing could be done
// (missing input or model_info, unwritable output).
int RunImportFront(const ImportFlags& flags) {
  base::Env& env = *base::Env::Default();
  std::optional<formats::FrontModelInfo> info;
  if (!flags.model_info.empty()) {
    absl::StatusOr<formats::FrontModelInfo> read =
        formats::ReadFrontModelInfo(flags.model_info, &env);
    if (!read.ok()) {
      absl::FPrintF(stderr, "import-front: %s\n", read.status().ToString());
      return 1;
    }
    info = *std::move(read);
  }
  // The house file itself, or the *.json files of a folder sorted by name (deterministic output).
  absl::StatusOr<std::vector<std::string>> files = base::ListJsonInputs(env, flags.house);
  if (!files.ok()) {
    absl::FPrintF(stderr, "import-front: %s\n", files.status().ToString());
    return 1;
  }
  const bool jsonl = flags.format == formats::SkRoomsFormat::kJsonLines;
  const fs::path rooms_dir = fs::path(flags.out) / "rooms";
  const fs::path rooms_jsonl = fs::path(flags.out) / formats::kRoomsJsonLinesFile;
  if (absl::Status s = env.CreateDirectories(jsonl ? flags.out : rooms_dir.string()); !s.ok()) {
    absl::FPrintF(stderr, "import-front: %s\n", s.message());
    return 1;
  }
  std::unique_ptr<formats::SkLinesWriter> lines;  // with --format jsonl: one line per house
  if (jsonl) {
    absl::StatusOr<std::unique_ptr<formats::SkLinesWriter>> opened =
        formats::SkLinesWriter::Open(rooms_jsonl.string());
    if (!opened.ok()) {
      absl::FPrintF(stderr, "import-front: %s\n", opened.status().message());
      return 1;
    }
    lines = *std::move(opened);
  }

  scene::ModelCatalog catalog;  // every house's models; the first house to define one wins
  int houses_written = 0, files_failed = 0, rooms_ok = 0, rooms_failed = 0, rooms_skipped = 0;
  int models_failed = 0, objects = 0, openings = 0;
  absl::flat_hash_set<std::string> written;  // file names under rooms/
  for (const fs::path file : *files) {
    absl::StatusOr<formats::FrontHouse> house =
        formats::ReadFrontHouse(file.string(), info ? &*info : nullptr, flags.options, &env);
    if (!house.ok()) {
      absl::FPrintF(stderr, "import-front: %s\n", house.status().message());
      ++files_failed;
      continue;
    }
    for (const absl::Status& s : house->catalog_errors) {
      absl::FPrintF(stderr, "import-front: %s\n", s.message());
      ++models_failed;
    }
    for (const formats::FrontSkippedRoom& skipped : house->skipped) {
      absl::PrintF("import-front: file '%s': room '%s' skipped: %s\n", file.filename().string(),
                   skipped.room_id, skipped.reason);
      ++rooms_skipped;
    }
    std::vector<scene::Room> rooms;
    for (absl::StatusOr<scene::Room>& room : house->rooms) {
      if (!room.ok()) {
        absl::FPrintF(stderr, "import-front: %s\n", room.status().message());
        ++rooms_failed;
        continue;
      }
      objects += static_cast<int>(room->objects.size());
      openings += static_cast<int>(room->openings.size());
      rooms.push_back(*std::move(room));
    }
    rooms_ok += static_cast<int>(rooms.size());
    if (rooms.empty()) {
      absl::PrintF("import-front: file '%s': no room to write\n", file.filename().string());
      continue;
    }
    // Named after the input file, so `layout` output names follow the dataset's file names (a
    // line of rooms.jsonl is named after its number: formats::SkLineName).
    std::string document = formats::WriteSkDocument(rooms, house->catalog, house->house_id);
    if (absl::Status s =
            jsonl ? lines->Add(document)
                  : env.WriteFileAtomically((rooms_dir / file.filename()).string(), document);
        !s.ok()) {
      absl::FPrintF(stderr, "import-front: %s\n", s.message());
      return 1;
    }
    ++houses_written;
    if (!jsonl) written.insert(file.filename().string());
    for (const std::string& id : house->catalog.SortedIds()) {
      if (catalog.Find(id) == nullptr) catalog.Add(*house->catalog.Find(id));
    }
  }
  if (lines != nullptr) {
    if (absl::Status s = lines->Close(); !s.ok()) {
      absl::FPrintF(stderr, "import-front: %s\n", s.message());
      return 1;
    }
  } else {
    std::error_code ec;
    fs::remove(rooms_jsonl, ec);
  }
  // Room files of an earlier import into the same folder that this one did not write would be
  // learnt from and laid out with the new catalog: remove them, as `corpus` does.
  if (absl::StatusOr<std::vector<std::string>> earlier = env.ListJsonFiles(rooms_dir.string());
      earlier.ok()) {
    for (const std::string& stale : *earlier) {
      std::error_code ec;
      if (!written.contains(fs::path(stale).filename().string())) fs::remove(stale, ec);
    }
  }
  const fs::path models = fs::path(flags.out) / "models.json";
  if (absl::Status s =
          env.WriteFileAtomically(models.string(), formats::WriteModelCatalog(catalog));
      !s.ok()) {
    absl::FPrintF(stderr, "import-front: %s\n", s.message());
    return 1;
  }
  absl::PrintF(
      "import-front: %d house files, %d written (%d failed): %d rooms (%d rejected, %d skipped), "
      "%d objects, %d openings, %d models (%d rejected) -> %s/%s, %s\n",
      files->size(), houses_written, files_failed, rooms_ok, rooms_failed, rooms_skipped, objects,
      openings, catalog.size(), models_failed, flags.out, RoomsTarget(flags.format),
      models.string());
  return files_failed + rooms_failed + models_failed > 0 ? 2 : 0;
}

HL_REGISTER_COMMAND("import-front", 15, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<ImportFlags>();
  CLI::App* sub = app.add_subcommand(
      "import-front",
      "Convert 3D-FRONT houses into SK-format rooms + models.json (exit 2: some input rejected)");
  sub->add_option("--house", flags->house, "3D-FRONT house JSON file or folder of them")
      ->required();
  sub->add_option("--model-info", flags->model_info,
                  "3D-FUTURE model_info.json (list or toolbox form): categories, sizes");
  sub->add_option("--out", flags->out, "Output folder (rooms/ or rooms.jsonl, models.json)")
      ->required();
  AddRoomsFormatOption(sub, &flags->format);
  sub->add_option("--min-furniture", flags->options.min_furniture,
                  "Skip rooms with fewer furniture items")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->callback([flags, &exit_code] { exit_code = RunImportFront(*flags); });
});

}  // namespace
}  // namespace hl::cli
