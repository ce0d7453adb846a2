#pragma once

// The mission-history routes of the REST API (issue 13): runs of a task or a robot, a task's
// series and dropped views, an assignment's progress, and what was inspected in a region
// between two times. Read-only: they run on the store's read connections beside the writer.

#include "adit/server/http_api.hpp"

namespace adit::storage {
class SqliteStore;
}

namespace adit::server {

/// Adds the /api/v1/history/... routes over `store` (which outlives `api`) to `api`.
void add_history_routes(HttpApi& api, const storage::SqliteStore& store);

/// The region of a spatial history query from `?near=x,y,z&radius=R` or
/// `?box=x0,y0,z0,x1,y1,z1`, with `?since=`/`?until=` (default: all time). Throws ApiError
/// (400) naming the parameter: neither or both of near and box, a radius missing or <= 0, a
/// malformed triple, an inverted box or time range.
[[nodiscard]] storage::SpatialQuery spatial_query_of(const ApiRequest& request);

}  // namespace adit::server
