#pragma once

// Every decision of the server (an allocation with the traversable distance that drove it, a
// re-allocation, a refused stale report, ...) is logged once with its reason and stored as an
// event of the database's audit log: one call does both.

#include <nlohmann/json.hpp>
#include <spdlog/common.h>
#include <spdlog/logger.h>

#include <memory>
#include <mutex>
#include <string_view>

namespace adit::storage {
class SqliteStore;
}

namespace adit::server {

class EventHub;

/// The log line and the stored event of each decision. Thread-safe: records from several
/// threads are stored and logged in the same order. `store` outlives it.
class EventLog {
 public:
  /// Logs to spdlog's default logger (see setup_logging).
  explicit EventLog(storage::SqliteStore& store);
  /// Logs to `logger` (not null, else std::invalid_argument); with a `hub` (outliving the
  /// log), every record is also published as a live `decision` event {id (the stored
  /// event's), level, actor, action, subject, detail}.
  EventLog(storage::SqliteStore& store, std::shared_ptr<spdlog::logger> logger,
           EventHub* hub = nullptr);

  /// Stores the event (SqliteStore::append_event) and logs "actor action subject: detail" at
  /// `level`. The event is stored whatever the logger's level. `fields` (an object, or null)
  /// are added to the live `decision` event only (e.g. mission_id, robot_id,
  /// traversable_distance of an allocation), never over its own keys. Throws
  /// std::invalid_argument on an empty actor or action, or `fields` neither null nor an
  /// object (nothing stored or logged); a failure of the database (storage::StorageError) is
  /// logged at error level and rethrown.
  void record(spdlog::level::level_enum level, std::string_view actor, std::string_view action,
              std::string_view subject, std::string_view detail,
              const nlohmann::json& fields = nullptr);

 private:
  storage::SqliteStore& store_;
  std::shared_ptr<spdlog::logger> logger_;
  EventHub* hub_;
  std::mutex mutex_;
};

}  // namespace adit::server
