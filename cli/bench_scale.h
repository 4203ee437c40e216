// `hyperlayout bench --scale N`: one job of N rooms through a loopback cluster (a coordinator with
// its journal and 1 worker x 2 slots, then 2 workers x 1 slot), the rooms streamed by a client
// that holds none of them (it cycles a small corpus under distinct ids). Prints rooms/s against
// the engine alone on the same machine, the coordinator's peak resident set and the journal's
// size: what the coordinator's memory does with the size of a job.
#pragma once

#include <cstdint>
#include <string>

namespace hl::cli {

// `dir` empty: a temporary folder, removed after. Returns the exit code.
int RunScaleBench(int64_t rooms, const std::string& dir);

}  // namespace hl::cli
