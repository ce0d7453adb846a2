#pragma once

// The mission report (issue 14, item 2): one self-contained HTML page about a stored mission,
// made from the database alone - a top view of the map with the tasks' ROIs and view poses
// and each robot's path, each run's time series as SVG charts, tables of the tasks, robots
// and events, and for routine monitoring the task's earlier runs and the map change since
// the last visit. No script, no external URL: it opens offline in any browser.

#include "adit/storage/sqlite_store.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace adit::server {

/// Bounds that keep a report a reasonable size whatever the mission's length.
struct MissionReportOptions {
  /// Most points per chart line and per robot path (longer series are thinned to every k-th
  /// sample, and the page says so); >= 2.
  std::size_t max_points{2000};
  /// Most cells along the longer side of the map's top view (each cell at least a voxel).
  std::size_t max_map_cells{320};
  /// Most events in the decision log (the first ones; the page says how many were left out).
  std::size_t max_events{2000};
  /// Most earlier runs per task in the trend table (newest first).
  std::size_t max_trend_runs{20};
};

/// The report of mission `mission_id` as one HTML document (UTF-8, CSS and SVG inline, every
/// string from the database escaped); nullopt when the store has no such mission. Works for
/// a mission in any state, with or without progress, results or a stored map. Throws
/// std::invalid_argument when `options.max_points` < 2 or `max_map_cells` < 8;
/// storage::StorageError when the database fails. Thread-safe (reads only).
[[nodiscard]] std::optional<std::string> render_mission_report(
    const storage::SqliteStore& store, std::int64_t mission_id,
    const MissionReportOptions& options = {});

}  // namespace adit::server
