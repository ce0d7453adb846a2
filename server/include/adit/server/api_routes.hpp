#pragma once

// The routes of the REST API (issue 13, server/openapi.yaml): maps, sites, tasks, robots,
// missions, schedules, the audit log and backups, each a request -> library call -> response
// over the Site, the Coordinator and the SqliteStore. Every body is checked whole (unknown
// members refused, each field named when it is wrong) before anything is written.

#include "adit/server/coordinator.hpp"
#include "adit/server/event_log.hpp"
#include "adit/server/http_api.hpp"
#include "adit/server/site.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <cstddef>
#include <filesystem>
#include <functional>

namespace adit::server {

class EventHub;

/// What the routes serve from; all outlive the HttpApi.
struct ApiContext {
  storage::SqliteStore& store;
  Site& site;
  Coordinator& coordinator;
  EventLog& log;
  /// The server's clock, Unix seconds (a new schedule's first due time).
  std::function<double()> clock;
  /// Where a backup is written before it is sent (and removed); must exist.
  std::filesystem::path backup_dir;
  /// The live events served at GET /api/v1/events (add_event_routes); none when null.
  EventHub* events{nullptr};
  /// Live event streams open at once at most (each holds a request thread), >= 1.
  std::size_t max_streams{4};
};

/// Adds every route of the REST API to `api` (before its
/// start). Throws std::invalid_argument on a context without a clock.
void add_api_routes(HttpApi& api, ApiContext context);

}  // namespace adit::server
