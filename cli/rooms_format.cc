#include "cli/rooms_format.h"

#include <map>

namespace hl::cli {

void AddRoomsFormatOption(CLI::App* command, formats::SkRoomsFormat* format) {
  const std::map<std::string, formats::SkRoomsFormat> names = {
      {"files", formats::SkRoomsFormat::kFiles}, {"jsonl", formats::SkRoomsFormat::kJsonLines}};
  command
      ->add_option("--format", *format,
                   "Rooms as files (OUT/rooms/*.json, one SK document each) or jsonl "
                   "(OUT/rooms.jsonl, one SK document per line)")
      ->transform(CLI::CheckedTransformer(names, CLI::ignore_case))
      ->default_str("files");
}

std::string RoomsTarget(formats::SkRoomsFormat format) {
  return format == formats::SkRoomsFormat::kJsonLines ? formats::kRoomsJsonLinesFile
                                                      : "rooms/*.json";
}

}  // namespace hl::cli
