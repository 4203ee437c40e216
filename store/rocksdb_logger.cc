#include "store/rocksdb_logger.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string_view>
#include <utility>

#include "spdlog/spdlog.h"

namespace hl::store {
namespace {

spdlog::level::level_enum SpdlogLevel(rocksdb::InfoLogLevel level) {
  switch (level) {
    case rocksdb::InfoLogLevel::WARN_LEVEL:
      return spdlog::level::warn;
    case rocksdb::InfoLogLevel::ERROR_LEVEL:
    case rocksdb::InfoLogLevel::FATAL_LEVEL:
      return spdlog::level::err;
    default:  // debug, info, header
      return spdlog::level::debug;
  }
}

class SpdlogRocksDbLogger : public rocksdb::Logger {
 public:
  explicit SpdlogRocksDbLogger(std::string name)
      : rocksdb::Logger(spdlog::should_log(spdlog::level::debug)
                            ? rocksdb::InfoLogLevel::INFO_LEVEL
                            : rocksdb::InfoLogLevel::WARN_LEVEL),
        name_(std::move(name)) {}

  using rocksdb::Logger::Logv;
  void Logv(const char* format, va_list ap) override {
    Logv(rocksdb::InfoLogLevel::INFO_LEVEL, format, ap);
  }
  void Logv(const rocksdb::InfoLogLevel level, const char* format, va_list ap) override {
    const spdlog::level::level_enum to = SpdlogLevel(level);
    if (level < GetInfoLogLevel() || !spdlog::should_log(to)) return;
    char line[1024];
    const int n = std::vsnprintf(line, sizeof(line), format, ap);
    if (n < 0) return;
    size_t size = std::min(static_cast<size_t>(n), sizeof(line) - 1);
    while (size > 0 && (line[size - 1] == '\n' || line[size - 1] == ' ')) --size;
    spdlog::log(to, "{}: rocksdb: {}", name_, std::string_view(line, size));
  }

 private:
  const std::string name_;
};

}  // namespace

std::shared_ptr<rocksdb::Logger> RocksDbLogger(std::string name) {
  return std::make_shared<SpdlogRocksDbLogger>(std::move(name));
}

}  // namespace hl::store
