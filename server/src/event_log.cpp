#include "adit/server/event_log.hpp"

#include "adit/storage/sqlite_store.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace adit::server {

EventLog::EventLog(storage::SqliteStore& store) : EventLog(store, spdlog::default_logger()) {}

EventLog::EventLog(storage::SqliteStore& store, std::shared_ptr<spdlog::logger> logger)
    : store_(store), logger_(std::move(logger)) {
  if (!logger_) throw std::invalid_argument("EventLog: the logger must not be null");
}

void EventLog::record(spdlog::level::level_enum level, std::string_view actor,
                      std::string_view action, std::string_view subject, std::string_view detail) {
  if (actor.empty() || action.empty()) {
    throw std::invalid_argument("EventLog::record: actor and action must not be empty (got '" +
                                std::string(actor) + "', '" + std::string(action) + "')");
  }
  std::string line(actor);
  line.append(" ").append(action);
  if (!subject.empty()) line.append(" ").append(subject);
  if (!detail.empty()) line.append(": ").append(detail);
  const std::lock_guard lock(mutex_);
  try {
    store_.append_event(actor, action, subject, detail);
  } catch (const storage::StorageError& e) {
    logger_->error("{} (not stored: {})", line, e.what());
    throw;
  }
  logger_->log(level, "{}", line);
}

}  // namespace adit::server
