// RocksDB's diagnostics through the process's log (spdlog) instead of a LOG file in the database
// folder. RocksDB's own file logger keeps writing after a failed write, and the Debian build of
// RocksDB asserts on that: on a full disk, opening a store or a journal aborted the process. The
// process's log also says which database a line is about.
#pragma once

#include <memory>
#include <string>

#include "rocksdb/env.h"

namespace hl::store {

// A logger for rocksdb::DBOptions::info_log: RocksDB's warnings and errors at spdlog's warn and
// error levels, its information (flushes, compactions, options) at debug, each line prefixed by
// `name` (e.g. "prior store /var/priors"). Lines RocksDB would format below the process's log level
// are not formatted.
std::shared_ptr<rocksdb::Logger> RocksDbLogger(std::string name);

}  // namespace hl::store
