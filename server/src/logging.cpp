#include "adit/server/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <stdexcept>
#include <vector>

namespace adit::server {

namespace {

// ISO 8601 local time with milliseconds and the UTC offset, then the level.
constexpr const char* kPattern = "%Y-%m-%dT%H:%M:%S.%e%z [%l] %v";

}  // namespace

spdlog::level::level_enum to_spdlog(LogLevel level) {
  switch (level) {
    case LogLevel::kTrace: return spdlog::level::trace;
    case LogLevel::kDebug: return spdlog::level::debug;
    case LogLevel::kInfo: return spdlog::level::info;
    case LogLevel::kWarn: return spdlog::level::warn;
    case LogLevel::kError: return spdlog::level::err;
  }
  return spdlog::level::info;
}

std::shared_ptr<spdlog::logger> make_logger(const LogConfig& config) {
  std::vector<spdlog::sink_ptr> sinks{std::make_shared<spdlog::sinks::stderr_sink_mt>()};
  if (!config.file.empty()) {
    try {
      sinks.push_back(
          std::make_shared<spdlog::sinks::basic_file_sink_mt>(config.file.string(), false));
    } catch (const spdlog::spdlog_ex& e) {
      throw std::invalid_argument("[log] file '" + config.file.string() +
                                  "' cannot be opened for appending: " + e.what());
    }
  }
  auto logger = std::make_shared<spdlog::logger>("adit-server", sinks.begin(), sinks.end());
  logger->set_pattern(kPattern);
  logger->set_level(to_spdlog(config.level));
  logger->flush_on(spdlog::level::trace);  // a line is in the file when the call returns
  return logger;
}

std::shared_ptr<spdlog::logger> setup_logging(const LogConfig& config) {
  auto logger = make_logger(config);
  spdlog::set_default_logger(logger);
  return logger;
}

}  // namespace adit::server
