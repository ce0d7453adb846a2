#include "adit/storage/sqlite_store.hpp"

#include "store_impl.hpp"

#include <string>

namespace adit::storage {

using internal::Connection;
using internal::Query;

namespace {

// Failed runs: ended by the robot other than completed (revocation is the server's doing).
constexpr int kFirstFailure = static_cast<int>(AssignmentStatus::kUnreachable);
constexpr int kLastFailure = static_cast<int>(AssignmentStatus::kRefused);

TaskRun run_row(const Query& q) {
  TaskRun run;
  run.assignment = internal::assignment_row(q, 0);
  run.result = internal::result_row(q, 12, run.assignment);
  return run;
}

// Runs with their results; `where` filters and orders, binding ?1 and LIMIT ?2 OFFSET ?3.
std::string runs_sql(std::string_view where) {
  return std::string("SELECT ") + internal::kAssignmentColumns + ", " + internal::kResultColumns +
         " FROM assignments a LEFT JOIN results r ON r.assignment = a.id WHERE " +
         std::string(where) + " ORDER BY a.created_s DESC, a.id DESC LIMIT ?2 OFFSET ?3";
}

// Spatial filter shared by views_in and runs_in: the R*Tree finds the segments whose bounds
// (32-bit, rounded outwards) meet the box and time range, then each sample of them is tested
// exactly. The unary + keeps SQLite on the rowid range of the segment rather than on every
// row of its assignment.
constexpr const char* kSpatialFrom =
    " FROM progress_rtree t JOIN progress_segments g ON g.id = t.id"
    " JOIN progress p ON p.id BETWEEN g.first_id AND g.last_id AND +p.assignment = g.assignment"
    " JOIN assignments a ON a.id = g.assignment"
    " WHERE t.max_x >= ?1 AND t.min_x <= ?4 AND t.max_y >= ?2 AND t.min_y <= ?5"
    " AND t.max_z >= ?3 AND t.min_z <= ?6 AND t.max_t >= ?7 AND t.min_t <= ?8"
    " AND p.x BETWEEN ?1 AND ?4 AND p.y BETWEEN ?2 AND ?5 AND p.z BETWEEN ?3 AND ?6"
    " AND p.stamp_s BETWEEN ?7 AND ?8"
    " AND (?9 IS NULL OR (p.x - ?10) * (p.x - ?10) + (p.y - ?11) * (p.y - ?11)"
    " + (p.z - ?12) * (p.z - ?12) <= ?9 * ?9)";

// Reads the dropped views of each run with a result (a second query per run of the page).
PageOf<TaskRun> with_dropped_views(Connection& c, PageOf<TaskRun> runs) {
  for (auto& run : runs.items) {
    if (run.result) run.result->dropped = internal::dropped_views(c, run.result->assignment_id);
  }
  return runs;
}

void bind_spatial(Query& q, const SpatialQuery& s) {
  const Box& b = s.bounds();
  const core::Vec3 c = 0.5 * (b.min + b.max);
  q.bind(1, b.min.x()).bind(2, b.min.y()).bind(3, b.min.z());
  q.bind(4, b.max.x()).bind(5, b.max.y()).bind(6, b.max.z());
  q.bind(7, s.from_s()).bind(8, s.to_s()).bind(9, s.radius());
  q.bind(10, c.x()).bind(11, c.y()).bind(12, c.z());
}

}  // namespace

PageOf<TaskRun> SqliteStore::task_runs(std::int64_t task_id, Page page) const {
  static const std::string sql = runs_sql("a.task_id = ?1");
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, task_id);
    internal::bind_page(q, 2, page);
    return with_dropped_views(c, internal::collect<TaskRun>(q, page, run_row));
  });
}

PageOf<DroppedViewHit> SqliteStore::task_dropped_views(std::int64_t task_id, Page page) const {
  static const std::string sql =
      "SELECT a.assignment_id, a.robot_id, r.recorded_s, d.plan_index, d.reason, d.detail"
      " FROM assignments a JOIN results r ON r.assignment = a.id"
      " JOIN dropped_views d ON d.assignment = a.id WHERE a.task_id = ?"
      " ORDER BY d.plan_index, r.recorded_s, a.id LIMIT ? OFFSET ?";
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, task_id);
    internal::bind_page(q, 2, page);
    return internal::collect<DroppedViewHit>(q, page, [](const Query& r) {
      return DroppedViewHit{
          r.text(0), r.text(1), r.real(2),
          core::DroppedView{static_cast<std::uint32_t>(r.int64(3)),
                            internal::enum_column<core::DropReason>(r, 4, 4), r.text(5)}};
    });
  });
}

PageOf<TaskRun> SqliteStore::robot_runs(std::string_view robot_id, bool failures_only,
                                        Page page) const {
  static const std::string sql =
      runs_sql("a.robot_id = ?1 AND (?4 = 0 OR a.status BETWEEN " + std::to_string(kFirstFailure) +
               " AND " + std::to_string(kLastFailure) + ")");
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, robot_id).bind(4, failures_only ? 1 : 0);
    internal::bind_page(q, 2, page);
    return with_dropped_views(c, internal::collect<TaskRun>(q, page, run_row));
  });
}

PageOf<core::ProgressSample> SqliteStore::task_series(std::int64_t task_id, double from_s,
                                                      double to_s, Page page) const {
  static const std::string sql =
      std::string("SELECT ") + internal::kProgressColumns +
      " FROM progress p JOIN assignments a ON a.id = p.assignment"
      " WHERE p.task_id = ? AND p.stamp_s BETWEEN ? AND ? ORDER BY p.stamp_s, p.id"
      " LIMIT ? OFFSET ?";
  internal::check_times(from_s, to_s, "task_series");
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, task_id).bind(2, from_s).bind(3, to_s);
    internal::bind_page(q, 4, page);
    return internal::collect<core::ProgressSample>(
        q, page, [](const Query& r) { return internal::progress_row(r, 0); });
  });
}

PageOf<core::ProgressSample> SqliteStore::assignment_progress(std::string_view assignment_id,
                                                              Page page) const {
  static const std::string sql = std::string("SELECT ") + internal::kProgressColumns +
                                 " FROM assignments a JOIN progress p ON p.assignment = a.id"
                                 " WHERE a.assignment_id = ? ORDER BY p.seq LIMIT ? OFFSET ?";
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    q.bind(1, assignment_id);
    internal::bind_page(q, 2, page);
    return internal::collect<core::ProgressSample>(
        q, page, [](const Query& r) { return internal::progress_row(r, 0); });
  });
}

PageOf<ViewHit> SqliteStore::views_in(const SpatialQuery& query, Page page) const {
  static const std::string sql = std::string("SELECT a.mission_id, a.task_id, ") +
                                 internal::kProgressColumns + kSpatialFrom +
                                 " ORDER BY p.stamp_s, p.id LIMIT ?13 OFFSET ?14";
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    bind_spatial(q, query);
    internal::bind_page(q, 13, page);
    return internal::collect<ViewHit>(q, page, [](const Query& r) {
      return ViewHit{r.int64(0), r.int64(1), internal::progress_row(r, 2)};
    });
  });
}

PageOf<RunHit> SqliteStore::runs_in(const SpatialQuery& query, Page page) const {
  static const std::string sql =
      std::string(
          "SELECT a.mission_id, a.task_id, a.assignment_id, a.robot_id, count(*), "
          "min(p.stamp_s) AS first_s, max(p.stamp_s)") +
      kSpatialFrom + " GROUP BY a.id ORDER BY first_s, a.id LIMIT ?13 OFFSET ?14";
  internal::check_page(page);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.c_str()));
    bind_spatial(q, query);
    internal::bind_page(q, 13, page);
    return internal::collect<RunHit>(q, page, [](const Query& r) {
      return RunHit{
          r.int64(0), r.int64(1), r.text(2), r.text(3), static_cast<std::size_t>(r.int64(4)),
          r.real(5),  r.real(6)};
    });
  });
}

}  // namespace adit::storage
