// `hyperlayout bench --layout N`: `hyperlayout layout` end to end on N default-corpus rooms
// (process start, reading the SK files, laying out, writing the layouts; previews off) beside the
// engine alone on the same rooms in the same run: what files in and out cost beside the engine.
#pragma once

#include <string>

namespace hl::cli {

// `dir` empty: a temporary folder, removed after. `rounds` runs of each, medians printed. Returns
// the exit code (1 when a `layout` run fails or lays out fewer rooms than it was given).
int RunLayoutBench(int rooms, int rounds, const std::string& dir);

}  // namespace hl::cli
