// `hyperlayout corpus`: generates the default synthetic designer corpus (design 8) and writes it
// as SK-format room files (or one JSON-lines file) plus models.json.
#include <CLI/CLI.hpp>
#include <chrono>
#include <map>
#include <set>
#include <string>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "cli/rooms_format.h"
#include "core/corpus/corpus.h"

namespace hl::cli {
namespace {

struct CorpusFlags {
  int rooms = 1000;
  uint64_t seed = 1;
  std::string out = "corpus";
  formats::SkRoomsFormat format = formats::SkRoomsFormat::kFiles;
};

int RunCorpus(const CorpusFlags& flags) {
  const auto start = std::chrono::steady_clock::now();
  corpus::CorpusOptions options;
  options.rooms = flags.rooms;
  options.seed = flags.seed;
  const corpus::Corpus generated = corpus::GenerateCorpus(options);
  const auto generated_at = std::chrono::steady_clock::now();
  if (absl::Status s =
          corpus::WriteCorpus(generated, flags.out, base::Env::Default(), flags.format);
      !s.ok()) {
    absl::FPrintF(stderr, "corpus: %s\n", s.ToString());
    return 1;
  }
  const auto written_at = std::chrono::steady_clock::now();

  std::map<std::string, int> per_type;
  std::set<std::string> models, categories;
  size_t objects = 0, openings = 0, l_shaped = 0;
  for (const scene::Room& room : generated.rooms) {
    ++per_type[room.type];
    objects += room.objects.size();
    openings += room.openings.size();
    if (room.shape.size() > 4) ++l_shaped;
    for (const scene::Object& o : room.objects) {
      models.insert(o.model_id);
      if (const scene::Model* m = generated.catalog.Find(o.model_id))
        categories.insert(m->category);
    }
  }
  const double gen_s = std::chrono::duration<double>(generated_at - start).count();
  const double write_s = std::chrono::duration<double>(written_at - generated_at).count();
  absl::PrintF("corpus: %d rooms (seed %d) -> %s/%s, %s/models.json\n", generated.rooms.size(),
               flags.seed, flags.out, RoomsTarget(flags.format), flags.out);
  for (const auto& [type, count] : per_type) absl::PrintF("  %-12s %6d rooms\n", type, count);
  absl::PrintF("  L-shaped     %6d rooms\n", l_shaped);
  absl::PrintF(
      "  objects      %6d (%.2f per room), openings %d\n", objects,
      generated.rooms.empty() ? 0.0 : static_cast<double>(objects) / generated.rooms.size(),
      openings);
  absl::PrintF("  models       %6d used of %d in the catalog, %d categories\n", models.size(),
               generated.catalog.size(), categories.size());
  absl::PrintF("  time         generate %.3f s (%.0f rooms/s), write %.3f s\n", gen_s,
               gen_s > 0 ? generated.rooms.size() / gen_s : 0.0, write_s);
  return 0;
}

HL_REGISTER_COMMAND("corpus", 10, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<CorpusFlags>();
  CLI::App* sub = app.add_subcommand(
      "corpus", "Generate the synthetic designer corpus (SK-format rooms + models.json)");
  sub->add_option("--rooms", flags->rooms, "Number of rooms")->check(CLI::Range(1, 10000000));
  sub->add_option("--seed", flags->seed, "Random seed (same seed, same bytes)");
  sub->add_option("--out", flags->out, "Output folder")->capture_default_str();
  AddRoomsFormatOption(sub, &flags->format);
  sub->callback([flags, &exit_code] { exit_code = RunCorpus(*flags); });
});

}  // namespace
}  // namespace hl::cli
