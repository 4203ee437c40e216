// The --format flag of the commands that write a dataset's rooms (corpus, import-front).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/formats/sk_lines.h"

namespace hl::cli {

// Adds --format files|jsonl (default files) to `command`, parsed into *format (which must outlive
// the parse).
void AddRoomsFormatOption(CLI::App* command, formats::SkRoomsFormat* format);

// Where `format` puts the rooms under the output folder: "rooms/*.json" or "rooms.jsonl".
std::string RoomsTarget(formats::SkRoomsFormat format);

}  // namespace hl::cli
