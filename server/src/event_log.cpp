#include "adit/server/event_log.hpp"

#include "adit/server/event_hub.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>

namespace adit::server {

EventLog::EventLog(storage::SqliteStore& store) : EventLog(store, spdlog::default_logger()) {}

EventLog::EventLog(storage::SqliteStore& store, std::shared_ptr<spdlog::logger> logger,
                   EventHub* hub)
    : store_(store), logger_(std::move(logger)), hub_(hub) {
  if (!logger_) throw std::invalid_argument("EventLog: the logger must not be null");
}

void EventLog::record(spdlog::level::level_enum level, std::string_view actor,
                      std::string_view action, std::string_view subject, std::string_view detail,
                      const nlohmann::json& fields) {
  if (actor.empty() || action.empty()) {
    throw std::invalid_argument("EventLog::record: actor and action must not be empty (got '" +
                                std::string(actor) + "', '" + std::string(action) + "')");
  }
  if (!fields.is_null() && !fields.is_object()) {
    throw std::invalid_argument("EventLog::record: fields must be a JSON object or null (got " +
                                std::string(fields.type_name()) + ")");
  }
  std::string line(actor);
  line.append(" ").append(action);
  if (!subject.empty()) line.append(" ").append(subject);
  if (!detail.empty()) line.append(": ").append(detail);
  const std::lock_guard lock(mutex_);
  std::int64_t id = 0;
  try {
    id = store_.append_event(actor, action, subject, detail);
  } catch (const storage::StorageError& e) {
    logger_->error("{} (not stored: {})", line, e.what());
    throw;
  }
  logger_->log(level, "{}", line);
  if (hub_ != nullptr) {
    nlohmann::json event = {{"id", id},
                            {"level", std::string(spdlog::level::to_string_view(level).data(),
                                                  spdlog::level::to_string_view(level).size())},
                            {"actor", actor},
                            {"action", action},
                            {"subject", subject},
                            {"detail", detail}};
    if (fields.is_object()) {
      for (auto it = fields.begin(); it != fields.end(); ++it) {
        if (!event.contains(it.key())) event[it.key()] = it.value();
      }
    }
    hub_->publish(
        "decision", std::move(event),
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  }
}

}  // namespace adit::server
