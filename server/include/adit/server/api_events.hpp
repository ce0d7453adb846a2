#pragma once

// The live events of the REST API (issue 13): GET /api/v1/events, Server-Sent Events from the
// server's EventHub (robot.state, progress, decision, task.finished, robot.lost,
// mission.ended, map.changed).

#include "adit/server/http_api.hpp"

#include <cstddef>

namespace adit::server {

class EventHub;

/// Adds GET /api/v1/events to `api`: `?types=a,b` (default every type; an unknown one is 400
/// naming `types`), `Last-Event-ID` (header, or `?last_event_id=` for clients that cannot set
/// it) replays what followed it from the hub's ring. The stream opens with `retry: 2000` and a
/// comment, sends a keep-alive comment after 15 s of silence and ends when the hub closes.
/// More than `max_streams` (>= 1) open streams at once: 503 unavailable. `hub` outlives `api`.
void add_event_routes(HttpApi& api, EventHub& hub, std::size_t max_streams);

}  // namespace adit::server
