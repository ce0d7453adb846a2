#pragma once

// adit-server's log (spdlog): one line per message, "2026-12-17T06:00:00.123+00:00 [info] ...",
// to stderr and, when the configuration names one, appended to a file.

#include "adit/server/server_config.hpp"

#include <spdlog/common.h>
#include <spdlog/logger.h>

#include <memory>

namespace adit::server {

/// The spdlog level of a configured one.
[[nodiscard]] spdlog::level::level_enum to_spdlog(LogLevel level);

/// A logger named "adit-server" at `config.level`, writing ISO 8601 timestamps (with the UTC
/// offset) and the level, to stderr and to `config.file` when set (appended, each line
/// flushed). Throws std::invalid_argument naming the file when it cannot be opened.
/// Thread-safe (spdlog's _mt sinks).
[[nodiscard]] std::shared_ptr<spdlog::logger> make_logger(const LogConfig& config);

/// make_logger, installed as spdlog's default logger (spdlog::info(...) and EventLog's
/// default go to it). Call before starting threads that log.
std::shared_ptr<spdlog::logger> setup_logging(const LogConfig& config);

}  // namespace adit::server
