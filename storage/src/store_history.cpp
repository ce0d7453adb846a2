#include "adit/storage/sqlite_store.hpp"

#include "schema.hpp"
#include "store_impl.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <queue>
#include <string>
#include <tuple>
#include <vector>

namespace adit::storage {

using internal::Connection;
using internal::Query;

namespace {

// Failed runs: ended by the robot other than completed (revocation is the server's doing).
constexpr int kFirstFailure = static_cast<int>(AssignmentStatus::kUnreachable);
constexpr int kLastFailure = static_cast<int>(AssignmentStatus::kRefused);

// Runs with their results, newest first; the key (created_s, row id) ends each row.
constexpr internal::Keyset kTaskRunsKey{"task_runs", "a.created_s, a.id", "ri", true};
constexpr internal::Keyset kRobotRunsKey{"robot_runs", "a.created_s, a.id", "ri", true};

internal::PagedSql runs_sql(const internal::Keyset& key, std::string_view where) {
  return internal::paged_sql(
      key, std::string(internal::kAssignmentColumns) + ", " + internal::kResultColumns,
      "assignments a LEFT JOIN results r ON r.assignment = a.id", where, 2);
}

// A run with its result and the result's dropped views (read only when it has some: the
// stored count is exact, record_result checks it).
TaskRun run_row(Connection& c, const Query& q) {
  TaskRun run;
  run.assignment = internal::assignment_row(q, 0);
  run.result = internal::result_row(q, 12, run.assignment);
  if (run.result && run.result->views_dropped > 0) {
    run.result->dropped = internal::dropped_views(c, q.int64(q.columns() - 1));
  }
  return run;
}

// Spatial filter of runs_in: the R*Tree finds the segments whose bounds (32-bit, rounded
// outwards) meet the box and time range, then each sample of them is tested exactly. The
// unary + keeps SQLite on the rowid range of the segment rather than on every row of its
// assignment.
constexpr const char* kSpatialFrom =
    "progress_index t"
    " JOIN progress p ON p.id BETWEEN t.first_id AND t.last_id AND +p.assignment = t.assignment"
    " JOIN assignments a ON a.id = t.assignment";
constexpr const char* kSpatialWhere =
    "t.max_x >= ?1 AND t.min_x <= ?4 AND t.max_y >= ?2 AND t.min_y <= ?5"
    " AND t.max_z >= ?3 AND t.min_z <= ?6 AND t.max_t >= ?7 AND t.min_t <= ?8"
    " AND p.x BETWEEN ?1 AND ?4 AND p.y BETWEEN ?2 AND ?5 AND p.z BETWEEN ?3 AND ?6"
    " AND p.stamp_s BETWEEN ?7 AND ?8"
    " AND (?9 IS NULL OR (p.x - ?10) * (p.x - ?10) + (p.y - ?11) * (p.y - ?11)"
    " + (p.z - ?12) * (p.z - ?12) <= ?9 * ?9)";

// The exact test of a sample of a segment (parameters as kSpatialWhere, the segment's
// first and last row and assignment ?13 ?14 ?15).
constexpr const char* kSegmentWhere =
    "a.id = ?15 AND p.id BETWEEN ?13 AND ?14 AND +p.assignment = a.id"
    " AND p.x BETWEEN ?1 AND ?4 AND p.y BETWEEN ?2 AND ?5 AND p.z BETWEEN ?3 AND ?6"
    " AND p.stamp_s BETWEEN ?7 AND ?8"
    " AND (?9 IS NULL OR (p.x - ?10) * (p.x - ?10) + (p.y - ?11) * (p.y - ?11)"
    " + (p.z - ?12) * (p.z - ?12) <= ?9 * ?9)";

// Binds the bounding box and time range to ?1..?8, from `from_s` when that is later.
void bind_bounds(Query& q, const SpatialQuery& s, double from_s) {
  const Box& b = s.bounds();
  q.bind(1, b.min.x()).bind(2, b.min.y()).bind(3, b.min.z());
  q.bind(4, b.max.x()).bind(5, b.max.y()).bind(6, b.max.z());
  q.bind(7, std::max(s.from_s(), from_s)).bind(8, s.to_s());
}

// Binds the whole region and time range to ?1..?12 (radius and centre from ?9).
void bind_spatial(Query& q, const SpatialQuery& s) {
  bind_bounds(q, s, s.from_s());
  const Box& b = s.bounds();
  const core::Vec3 c = 0.5 * (b.min + b.max);
  q.bind(9, s.radius()).bind(10, c.x()).bind(11, c.y()).bind(12, c.z());
}

}  // namespace

PageOf<TaskRun> SqliteStore::task_runs(std::int64_t task_id, Page page) const {
  static const auto sql = runs_sql(kTaskRunsKey, "a.task_id = ?1");
  const auto cursor = internal::check_page(page, kTaskRunsKey);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, task_id);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<TaskRun>(q, page, kTaskRunsKey,
                                      [&](const Query& r) { return run_row(c, r); });
  });
}

PageOf<DroppedViewHit> SqliteStore::task_dropped_views(std::int64_t task_id, Page page) const {
  static constexpr internal::Keyset key{"task_dropped_views",
                                        "d.plan_index, r.recorded_s, a.id, d.position", "irii"};
  static const auto sql = internal::paged_sql(
      key, "a.assignment_id, a.robot_id, r.recorded_s, d.plan_index, d.reason, d.detail",
      "assignments a JOIN results r ON r.assignment = a.id"
      " JOIN dropped_views d ON d.assignment = a.id",
      "a.task_id = ?1", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, task_id);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<DroppedViewHit>(q, page, key, [](const Query& r) {
      return DroppedViewHit{
          r.text(0), r.text(1), r.real(2),
          core::DroppedView{static_cast<std::uint32_t>(r.int64(3)),
                            internal::enum_column<core::DropReason>(r, 4, 4), r.text(5)}};
    });
  });
}

PageOf<TaskRun> SqliteStore::robot_runs(std::string_view robot_id, bool failures_only,
                                        Page page) const {
  static const auto sql =
      runs_sql(kRobotRunsKey, "a.robot_id = ?1 AND (?6 = 0 OR a.status BETWEEN " +
                                  std::to_string(kFirstFailure) + " AND " +
                                  std::to_string(kLastFailure) + ")");
  const auto cursor = internal::check_page(page, kRobotRunsKey);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, robot_id).bind(6, failures_only ? 1 : 0);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<TaskRun>(q, page, kRobotRunsKey,
                                      [&](const Query& r) { return run_row(c, r); });
  });
}

PageOf<core::ProgressSample> SqliteStore::task_series(std::int64_t task_id, double from_s,
                                                      double to_s, Page page) const {
  static constexpr internal::Keyset key{"task_series", "p.stamp_s, p.id", "ri"};
  static const auto sql = internal::paged_sql(
      key, internal::kProgressColumns, "progress p JOIN assignments a ON a.id = p.assignment",
      "p.task_id = ?1 AND p.stamp_s BETWEEN ?2 AND ?3", 4);
  internal::check_times(from_s, to_s, "task_series");
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, task_id).bind(2, from_s).bind(3, to_s);
    internal::bind_page(q, 4, page, cursor);
    return internal::collect<core::ProgressSample>(
        q, page, key, [](const Query& r) { return internal::progress_row(r, 0); });
  });
}

PageOf<core::ProgressSample> SqliteStore::assignment_progress(std::string_view assignment_id,
                                                              Page page) const {
  static constexpr internal::Keyset key{"assignment_progress", "p.seq", "i"};
  static const auto sql = internal::paged_sql(
      key, internal::kProgressColumns, "assignments a JOIN progress p ON p.assignment = a.id",
      "a.assignment_id = ?1", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, assignment_id);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<core::ProgressSample>(
        q, page, key, [](const Query& r) { return internal::progress_row(r, 0); });
  });
}

PageOf<ViewHit> SqliteStore::views_in(const SpatialQuery& query, Page page) const {
  // By time, window after window: [from, t1], (t1, t2], ... of doubling length, each the
  // segments meeting the region and the window in the order of their earliest time (R*Tree
  // bounds are rounded outwards: never later than their samples), each sample of them in the
  // window tested exactly, until the page is full. Once it is, every sample up to the end of
  // the window was seen, so the page holds the earliest ones. One R*Tree query over the whole
  // history visits every node whose box meets the region in space (revisits of one place
  // are spread over all its nodes: ~1 ms on 2 M rows); a short window visits a few.
  static constexpr internal::Keyset key{"views_in", "p.stamp_s, p.id", "ri"};
  static const std::string segments_sql =
      "SELECT t.first_id, t.last_id, t.assignment, t.min_t FROM progress_index t WHERE t.max_x >= "
      "?1 AND t.min_x <= ?4 AND t.max_y >= ?2 AND t.min_y <= ?5"
      " AND t.max_z >= ?3 AND t.min_z <= ?6 AND t.max_t >= ?7 AND t.min_t <= ?8"
      " ORDER BY t.min_t, t.id";
  static const std::string samples_sql = std::string("SELECT a.mission_id, a.task_id, ") +
                                         internal::kProgressColumns +
                                         ", p.stamp_s, p.id FROM assignments a JOIN progress p"
                                         " WHERE " +
                                         kSegmentWhere;
  static const std::string samples_after_sql = samples_sql + " AND (p.stamp_s, p.id) > (?16, ?17)";
  // The stamps of the first and last rows stored: where the windows start and where the
  // last one takes in the rest (hints only: the last window always reaches `to`).
  static constexpr const char* first_sql = "SELECT stamp_s FROM progress ORDER BY id LIMIT 1";
  static constexpr const char* last_sql = "SELECT stamp_s FROM progress ORDER BY id DESC LIMIT 1";
  constexpr double kWindowsPerHistory = 4096.0;  // the first window's share of the history
  const auto cursor = internal::check_page(page, key);
  const double after_s = cursor.empty() ? query.from_s() : std::get<double>(cursor.values[0]);
  const std::size_t wanted = page.offset + page.limit + 1;  // to learn whether more follow
  struct Found {
    double stamp_s;
    std::int64_t id;
    ViewHit hit;
  };
  return impl_->read([&](Connection& c) {
    const auto stamp = [&c](const char* sql) -> std::optional<double> {
      Query q(c.prepare(sql));
      if (!q.step()) return std::nullopt;
      return q.real(0);
    };
    const auto first_s = stamp(first_sql);
    const auto last_s = stamp(last_sql);
    const double from = std::max(after_s, query.from_s());
    const double to = query.to_s();
    const double start = std::max(from, first_s.value_or(from));
    double length = std::max(1.0, (last_s.value_or(start) - start) / kWindowsPerHistory);
    std::vector<Found> found;
    found.reserve(std::min(wanted, Page::kMaxLimit + 1) + internal::kSegmentRows);
    std::priority_queue<std::pair<double, std::int64_t>> kept;  // the `wanted` smallest keys
    struct Segment {
      std::int64_t first, last, assignment;
      double min_t;
    };
    std::vector<Segment> segments;
    double lo = from;  // the window is [lo, hi] (the first) or (lo, hi]
    bool first_window = true;
    while (kept.size() < wanted && lo <= to) {
      double hi = start + length;
      if (!(hi < to) || !last_s || hi >= *last_s) hi = to;  // the last window: the rest
      const double lo_in = first_window ? lo : std::nextafter(lo, to);
      segments.clear();
      {
        Query q(c.prepare(segments_sql.c_str()));
        bind_bounds(q, query, lo_in);
        q.bind(8, hi);
        while (q.step()) segments.push_back({q.int64(0), q.int64(1), q.int64(2), q.real(3)});
      }
      for (const Segment& g : segments) {
        if (kept.size() == wanted && g.min_t > kept.top().first) break;
        Query q(c.prepare(cursor.empty() ? samples_sql.c_str() : samples_after_sql.c_str()));
        bind_spatial(q, query);
        q.bind(7, std::max(lo_in, query.from_s())).bind(8, hi);
        q.bind(13, g.first).bind(14, g.last).bind(15, g.assignment);
        if (!cursor.empty()) {
          q.bind(16, std::get<double>(cursor.values[0]));
          q.bind(17, std::get<std::int64_t>(cursor.values[1]));
        }
        while (q.step()) {
          const std::int64_t id = q.int64(q.columns() - 1);
          found.push_back({q.real(q.columns() - 2), id,
                           ViewHit{q.int64(0), q.int64(1), internal::progress_row(q, 2)}});
          kept.emplace(found.back().stamp_s, id);
          if (kept.size() > wanted) kept.pop();
        }
      }
      if (hi >= to) break;
      lo = hi;
      first_window = false;
      length *= 2.0;
    }
    // Sorted by key through their indices (moving the samples themselves costs more).
    std::vector<std::size_t> order(found.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return std::tie(found[a].stamp_s, found[a].id) < std::tie(found[b].stamp_s, found[b].id);
    });
    PageOf<ViewHit> out;
    out.items.reserve(std::min(page.limit, found.size()));
    for (std::size_t k = page.offset; k < found.size() && out.items.size() < page.limit; ++k) {
      out.items.push_back(std::move(found[order[k]].hit));
    }
    if (found.size() > page.offset + page.limit) {
      const Found& last = found[order[page.offset + page.limit - 1]];
      out.more = true;
      out.next = internal::encode_cursor(key, {last.stamp_s, last.id});
    }
    return out;
  });
}

PageOf<RunHit> SqliteStore::runs_in(const SpatialQuery& query, Page page) const {
  // Aggregated by run (every matching sample counts), ordered by first match then row id:
  // the page after a cursor keeps the runs whose (first match, row id) comes after it.
  static constexpr internal::Keyset key{"runs_in", "min(p.stamp_s), a.id", "ri"};
  static const auto sql = internal::paged_sql(
      key,
      "a.mission_id, a.task_id, a.assignment_id, a.robot_id, count(*), min(p.stamp_s), "
      "max(p.stamp_s)",
      kSpatialFrom, kSpatialWhere, 13, "a.id");
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    bind_spatial(q, query);
    internal::bind_page(q, 13, page, cursor);
    return internal::collect<RunHit>(q, page, key, [](const Query& r) {
      return RunHit{
          r.int64(0), r.int64(1), r.text(2), r.text(3), static_cast<std::size_t>(r.int64(4)),
          r.real(5),  r.real(6)};
    });
  });
}

}  // namespace adit::storage
