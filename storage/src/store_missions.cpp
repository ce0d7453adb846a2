#include "adit/storage/sqlite_store.hpp"

#include "schema.hpp"
#include "store_impl.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace adit::storage {

using internal::Connection;
using internal::Query;
using internal::refuse;

namespace {

constexpr const char* kMissionColumns =
    "id, name, map_id, map_version, requested_by, status, created_s, started_s, ended_s";

MissionRecord mission_row(Connection& c, const Query& q) {
  MissionRecord m;
  m.id = q.int64(0);
  m.mission.name = q.text(1);
  m.mission.map_id = q.text(2);
  m.mission.map_version = q.uint64(3);
  m.mission.requested_by = q.text(4);
  m.status = internal::enum_column<MissionStatus>(q, 5, 5);
  m.created_s = q.real(6);
  m.started_s = q.opt_real(7);
  m.ended_s = q.opt_real(8);
  Query t(c.prepare("SELECT task_id FROM mission_tasks WHERE mission_id = ? ORDER BY position"));
  t.bind(1, m.id);
  while (t.step()) m.mission.task_ids.push_back(t.int64(0));
  return m;
}

bool is_end(MissionStatus s) {
  return s == MissionStatus::kCompleted || s == MissionStatus::kAborted ||
         s == MissionStatus::kFailed;
}

// What the writer needs to know about an assignment.
struct AssignmentKey {
  std::int64_t row{0};
  std::uint64_t epoch{0};
  std::int64_t task_id{0};
  std::string robot_id;
  AssignmentStatus status{AssignmentStatus::kPending};
};

std::optional<AssignmentKey> find_assignment(Connection& c, std::string_view assignment_id) {
  Query q(c.prepare(
      "SELECT id, epoch, task_id, robot_id, status FROM assignments WHERE assignment_id = ?"));
  if (!q.bind(1, assignment_id).step()) return std::nullopt;
  return AssignmentKey{q.int64(0), q.uint64(1), q.int64(2), q.text(3),
                       internal::enum_column<AssignmentStatus>(q, 4, 8)};
}

std::string not_found(std::string_view what, std::string_view id) {
  return std::string(what) + " " + std::string(id) + " not found";
}

std::string stale(std::string_view id, std::uint64_t given, std::uint64_t current) {
  return "assignment " + std::string(id) + ": epoch " + std::to_string(given) +
         " is not above the current epoch " + std::to_string(current);
}

// Consecutive stored samples of one assignment, indexed as one R*Tree entry.
struct Segment {
  std::int64_t first_id{0};
  std::int64_t last_id{0};
  std::size_t rows{0};
  core::Vec3 lo{core::Vec3::Zero()};
  core::Vec3 hi{core::Vec3::Zero()};
  double t_lo{0.0};
  double t_hi{0.0};

  void add(std::int64_t id, const core::ProgressSample& s) {
    if (rows++ == 0) {
      first_id = id;
      lo = hi = s.pose.position;
      t_lo = t_hi = s.stamp_s;
    }
    last_id = id;
    lo = lo.cwiseMin(s.pose.position);
    hi = hi.cwiseMax(s.pose.position);
    t_lo = std::min(t_lo, s.stamp_s);
    t_hi = std::max(t_hi, s.stamp_s);
  }

  void store(Connection& c, std::int64_t assignment) const {
    Query q(c.prepare("INSERT INTO progress_index VALUES (NULL, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    q.bind(1, lo.x()).bind(2, hi.x()).bind(3, lo.y()).bind(4, hi.y()).bind(5, lo.z());
    q.bind(6, hi.z()).bind(7, t_lo).bind(8, t_hi).bind(9, assignment).bind(10, first_id);
    q.bind(11, last_id).run();
  }
};

bool robot_exists(Connection& c, std::string_view robot_id) {
  return Query(c.prepare("SELECT 1 FROM robots WHERE robot_id = ?")).bind(1, robot_id).step();
}

}  // namespace

// ---- missions -----------------------------------------------------------------------

Result<std::int64_t> SqliteStore::create_mission(const NewMission& mission,
                                                 std::string_view actor) {
  internal::require_text(mission.name, "NewMission.name");
  internal::require_text(mission.map_id, "NewMission.map_id");
  if (mission.task_ids.empty())
    throw std::invalid_argument("NewMission.task_ids must not be empty");
  if (std::set(mission.task_ids.begin(), mission.task_ids.end()).size() !=
      mission.task_ids.size()) {
    throw std::invalid_argument("NewMission.task_ids must not repeat a task");
  }
  return impl_->write([&](Connection& c) -> Result<std::int64_t> {
    Query v(c.prepare("SELECT 1 FROM map_versions WHERE map_id = ? AND version = ?"));
    if (!v.bind(1, mission.map_id).bind(2, mission.map_version).step()) {
      return refuse<std::int64_t>(Outcome::kNotFound, "map " + mission.map_id + " version " +
                                                          std::to_string(mission.map_version) +
                                                          " not found");
    }
    for (const auto id : mission.task_ids) {
      Query t(c.prepare("SELECT 1 FROM tasks WHERE id = ? AND deleted_s IS NULL"));
      if (!t.bind(1, id).step()) {
        return refuse<std::int64_t>(Outcome::kNotFound, not_found("task", std::to_string(id)));
      }
    }
    Query(c.prepare("INSERT INTO missions (name, map_id, map_version, requested_by, status, "
                    "created_s) VALUES (?, ?, ?, ?, ?, ?)"))
        .bind(1, mission.name)
        .bind(2, mission.map_id)
        .bind(3, mission.map_version)
        .bind(4, mission.requested_by)
        .bind(5, static_cast<int>(MissionStatus::kPlanned))
        .bind(6, impl_->now())
        .run();
    Result<std::int64_t> r;
    r.value = c.last_insert_id();
    int position = 0;
    for (const auto id : mission.task_ids) {
      Query(c.prepare("INSERT INTO mission_tasks (mission_id, position, task_id) VALUES (?, ?, ?)"))
          .bind(1, r.value)
          .bind(2, position++)
          .bind(3, id)
          .run();
    }
    impl_->event(c, actor, "mission.create", "mission:" + std::to_string(r.value),
                 mission.name + " (" + std::to_string(mission.task_ids.size()) + " tasks)");
    return r;
  });
}

Result<> SqliteStore::set_mission_status(std::int64_t id, MissionStatus status,
                                         std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    Query(c.prepare("UPDATE missions SET status = ?1, "
                    "started_s = CASE WHEN ?2 THEN coalesce(started_s, ?4) ELSE started_s END, "
                    "ended_s = CASE WHEN ?3 THEN ?4 ELSE ended_s END WHERE id = ?5"))
        .bind(1, static_cast<int>(status))
        .bind(2, status == MissionStatus::kRunning ? 1 : 0)
        .bind(3, is_end(status) ? 1 : 0)
        .bind(4, impl_->now())
        .bind(5, id)
        .run();
    if (c.changes() == 0)
      return refuse(Outcome::kNotFound, not_found("mission", std::to_string(id)));
    impl_->event(c, actor, "mission.status", "mission:" + std::to_string(id),
                 std::string(to_string(status)));
    return {};
  });
}

std::optional<MissionRecord> SqliteStore::mission(std::int64_t id) const {
  static const std::string sql =
      std::string("SELECT ") + kMissionColumns + " FROM missions WHERE id = ?";
  return impl_->read([&](Connection& c) -> std::optional<MissionRecord> {
    Query q(c.prepare(sql.c_str()));
    if (!q.bind(1, id).step()) return std::nullopt;
    return mission_row(c, q);
  });
}

PageOf<MissionRecord> SqliteStore::missions(const MissionQuery& query, Page page) const {
  static constexpr internal::Keyset key{"missions", "created_s, id", "ri"};
  static const auto sql =
      internal::paged_sql(key, kMissionColumns, "missions",
                          "created_s BETWEEN ?1 AND ?2 AND (?3 IS NULL OR status = ?3)", 4);
  internal::check_times(query.from_s, query.to_s, "MissionQuery");
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, query.from_s).bind(2, query.to_s);
    if (query.status) {
      q.bind(3, static_cast<int>(*query.status));
    } else {
      q.bind(3, std::nullopt);
    }
    internal::bind_page(q, 4, page, cursor);
    return internal::collect<MissionRecord>(q, page, key,
                                            [&](const Query& r) { return mission_row(c, r); });
  });
}

// ---- assignments --------------------------------------------------------------------

Result<> SqliteStore::create_assignment(const NewAssignment& a, std::string_view actor) {
  internal::require_text(a.assignment_id, "NewAssignment.assignment_id");
  internal::require_text(a.robot_id, "NewAssignment.robot_id");
  if (a.epoch < 1 || a.epoch > static_cast<std::uint64_t>(INT64_MAX)) {
    throw std::invalid_argument("NewAssignment.epoch must be in 1..2^63-1");
  }
  if (a.rank < 0) throw std::invalid_argument("NewAssignment.rank must be >= 0");
  if (!std::isfinite(a.traversable_distance) || a.traversable_distance < 0.0) {
    throw std::invalid_argument("NewAssignment.traversable_distance must be finite and >= 0 m");
  }
  return impl_->write([&](Connection& c) -> Result<> {
    if (find_assignment(c, a.assignment_id)) {
      return refuse(Outcome::kConflict, "assignment " + a.assignment_id + " exists already");
    }
    if (!Query(c.prepare("SELECT 1 FROM missions WHERE id = ?")).bind(1, a.mission_id).step()) {
      return refuse(Outcome::kNotFound, not_found("mission", std::to_string(a.mission_id)));
    }
    if (!Query(c.prepare("SELECT 1 FROM tasks WHERE id = ?")).bind(1, a.task_id).step()) {
      return refuse(Outcome::kNotFound, not_found("task", std::to_string(a.task_id)));
    }
    if (!robot_exists(c, a.robot_id))
      return refuse(Outcome::kNotFound, not_found("robot", a.robot_id));
    Query(c.prepare("INSERT INTO assignments (assignment_id, mission_id, task_id, robot_id, "
                    "epoch, rank, distance, status, created_s, reason) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, '')"))
        .bind(1, a.assignment_id)
        .bind(2, a.mission_id)
        .bind(3, a.task_id)
        .bind(4, a.robot_id)
        .bind(5, a.epoch)
        .bind(6, a.rank)
        .bind(7, a.traversable_distance)
        .bind(8, static_cast<int>(AssignmentStatus::kPending))
        .bind(9, impl_->now())
        .run();
    impl_->event(c, actor, "assignment.create", "assignment:" + a.assignment_id,
                 "task " + std::to_string(a.task_id) + " to " + a.robot_id + ", epoch " +
                     std::to_string(a.epoch));
    return {};
  });
}

Result<> SqliteStore::revoke_assignment(std::string_view assignment_id, std::uint64_t new_epoch,
                                        std::string_view reason, std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    const auto key = find_assignment(c, assignment_id);
    if (!key) return refuse(Outcome::kNotFound, not_found("assignment", assignment_id));
    if (new_epoch <= key->epoch || new_epoch > static_cast<std::uint64_t>(INT64_MAX)) {
      return refuse(Outcome::kStaleEpoch, stale(assignment_id, new_epoch, key->epoch));
    }
    Query(c.prepare("UPDATE assignments SET epoch = ?, status = ?, ended_s = ?, reason = ? "
                    "WHERE id = ?"))
        .bind(1, new_epoch)
        .bind(2, static_cast<int>(AssignmentStatus::kRevoked))
        .bind(3, impl_->now())
        .bind(4, reason)
        .bind(5, key->row)
        .run();
    impl_->event(c, actor, "assignment.revoke", "assignment:" + std::string(assignment_id),
                 "epoch " + std::to_string(new_epoch) + ": " + std::string(reason));
    return {};
  });
}

Result<> SqliteStore::reissue_assignment(std::string_view assignment_id, std::uint64_t new_epoch,
                                         std::string_view robot_id, std::string_view actor) {
  internal::require_text(robot_id, "robot_id");
  return impl_->write([&](Connection& c) -> Result<> {
    const auto key = find_assignment(c, assignment_id);
    if (!key) return refuse(Outcome::kNotFound, not_found("assignment", assignment_id));
    if (new_epoch <= key->epoch || new_epoch > static_cast<std::uint64_t>(INT64_MAX)) {
      return refuse(Outcome::kStaleEpoch, stale(assignment_id, new_epoch, key->epoch));
    }
    if (Query(c.prepare("SELECT 1 FROM results WHERE assignment = ?")).bind(1, key->row).step()) {
      return refuse(Outcome::kConflict, "assignment " + std::string(assignment_id) +
                                            " has a result; create a new assignment instead");
    }
    if (!robot_exists(c, robot_id)) return refuse(Outcome::kNotFound, not_found("robot", robot_id));
    Query(c.prepare("UPDATE assignments SET epoch = ?, robot_id = ?, status = ?, started_s = NULL, "
                    "ended_s = NULL, reason = '' WHERE id = ?"))
        .bind(1, new_epoch)
        .bind(2, robot_id)
        .bind(3, static_cast<int>(AssignmentStatus::kPending))
        .bind(4, key->row)
        .run();
    impl_->event(c, actor, "assignment.reissue", "assignment:" + std::string(assignment_id),
                 "to " + std::string(robot_id) + ", epoch " + std::to_string(new_epoch));
    return {};
  });
}

std::optional<AssignmentRecord> SqliteStore::assignment(std::string_view assignment_id) const {
  static const std::string sql = std::string("SELECT ") + internal::kAssignmentColumns +
                                 " FROM assignments a WHERE a.assignment_id = ?";
  return impl_->read([&](Connection& c) -> std::optional<AssignmentRecord> {
    Query q(c.prepare(sql.c_str()));
    if (!q.bind(1, assignment_id).step()) return std::nullopt;
    return internal::assignment_row(q, 0);
  });
}

PageOf<AssignmentRecord> SqliteStore::open_assignments(Page page) const {
  static constexpr internal::Keyset key{"open_assignments", "a.id", "i"};
  static const auto sql = internal::paged_sql(key, internal::kAssignmentColumns, "assignments a",
                                              "a.status IN (?1, ?2)", 3);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, static_cast<int>(AssignmentStatus::kPending));
    q.bind(2, static_cast<int>(AssignmentStatus::kActive));
    internal::bind_page(q, 3, page, cursor);
    return internal::collect<AssignmentRecord>(
        q, page, key, [](const Query& r) { return internal::assignment_row(r, 0); });
  });
}

PageOf<AssignmentRecord> SqliteStore::mission_assignments(std::int64_t mission_id,
                                                          Page page) const {
  static constexpr internal::Keyset key{"mission_assignments", "a.rank, a.id", "ii"};
  static const auto sql = internal::paged_sql(key, internal::kAssignmentColumns, "assignments a",
                                              "a.mission_id = ?1", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, mission_id);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<AssignmentRecord>(
        q, page, key, [](const Query& r) { return internal::assignment_row(r, 0); });
  });
}

// ---- reports from robots ------------------------------------------------------------

ProgressBatchResult SqliteStore::append_progress(std::span<const core::ProgressSample> samples) {
  for (const auto& s : samples) {
    internal::require_text(s.assignment_id, "ProgressSample.assignment_id");
    core::require_finite(s.pose.position, "ProgressSample.pose.position");
    core::require_finite(s.pose.yaw, "ProgressSample.pose.yaw");
    core::require_finite(s.stamp_s, "ProgressSample.stamp_s");
    if (s.seq > static_cast<std::uint64_t>(INT64_MAX)) {
      throw std::invalid_argument("ProgressSample.seq must be below 2^63");
    }
  }
  ProgressBatchResult out;
  if (samples.empty()) return out;
  return impl_->write([&](Connection& c) {
    std::unordered_map<std::string_view, std::optional<AssignmentKey>> keys;
    std::unordered_map<std::int64_t, Segment> segments;  // by assignment row
    const double now = impl_->now();
    for (const auto& s : samples) {
      auto [it, fresh] = keys.try_emplace(s.assignment_id);
      if (fresh) it->second = find_assignment(c, s.assignment_id);
      auto& key = it->second;
      if (!key || s.epoch > key->epoch) {
        ++out.unknown;
        continue;
      }
      if (s.epoch < key->epoch) {
        ++out.stale;
        continue;
      }
      Query q(c.prepare(
          "INSERT OR IGNORE INTO progress (assignment, task_id, epoch, seq, stamp_s, phase, x, y, "
          "z, yaw, mode, gamma_s, viewing_distance, viewing_distance_error, utility, rmse_before, "
          "rmse_after, views_visited, views_planned, path_length, views_dropped, taking_view, "
          "coverage, gsd_mm) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
      q.bind(1, key->row).bind(2, key->task_id).bind(3, s.epoch).bind(4, s.seq);
      q.bind(5, s.stamp_s).bind(6, static_cast<int>(s.phase)).bind(7, s.pose.position.x());
      q.bind(8, s.pose.position.y()).bind(9, s.pose.position.z()).bind(10, s.pose.yaw);
      q.bind(11, static_cast<int>(s.mode)).bind(12, s.gamma_s).bind(13, s.viewing_distance);
      q.bind(14, s.viewing_distance_error).bind(15, s.utility).bind(16, s.rmse_before);
      q.bind(17, s.rmse_after).bind(18, static_cast<std::int64_t>(s.views_visited));
      q.bind(19, static_cast<std::int64_t>(s.views_planned)).bind(20, s.path_length);
      q.bind(21, static_cast<std::int64_t>(s.views_dropped)).bind(22, s.taking_view ? 1 : 0);
      q.bind(23, s.coverage).bind(24, s.gsd_mm).run();
      if (c.changes() == 0) {
        ++out.duplicates;
        continue;
      }
      ++out.stored;
      Segment& segment = segments[key->row];
      segment.add(c.last_insert_id(), s);
      if (segment.rows == internal::kSegmentRows) {
        segment.store(c, key->row);
        segment = Segment{};
      }
      if (key->status == AssignmentStatus::kPending) {
        Query(c.prepare("UPDATE assignments SET status = ?, started_s = coalesce(started_s, ?) "
                        "WHERE id = ?"))
            .bind(1, static_cast<int>(AssignmentStatus::kActive))
            .bind(2, now)
            .bind(3, key->row)
            .run();
        key->status = AssignmentStatus::kActive;
      }
    }
    for (const auto& [assignment, segment] : segments) {
      if (segment.rows > 0) segment.store(c, assignment);
    }
    return out;
  });
}

Result<> SqliteStore::record_result(const core::TaskResult& result) {
  internal::require_text(result.assignment_id, "TaskResult.assignment_id");
  internal::require_text(result.robot_id, "TaskResult.robot_id");
  core::check_dropped_views(result);
  return impl_->write([&](Connection& c) -> Result<> {
    const auto key = find_assignment(c, result.assignment_id);
    if (!key) return refuse(Outcome::kNotFound, not_found("assignment", result.assignment_id));
    if (result.epoch < key->epoch) {
      return refuse(Outcome::kStaleEpoch, "assignment " + result.assignment_id + ": result epoch " +
                                              std::to_string(result.epoch) +
                                              " is older than the current epoch " +
                                              std::to_string(key->epoch));
    }
    if (result.epoch > key->epoch || result.task_id != key->task_id ||
        result.robot_id != key->robot_id) {
      return refuse(Outcome::kConflict, "result for assignment " + result.assignment_id +
                                            " does not match its epoch, task or robot");
    }
    Query q(
        c.prepare("INSERT OR IGNORE INTO results (assignment, epoch, status, reason, duration_s, "
                  "path_length, views_visited, views_planned, mean_utility, min_utility, "
                  "rms_distance_error, adaptive_share, recorded_s, views_dropped, "
                  "coverage_at_spec, mean_gsd_mm, max_gsd_mm, settle_time_s, steady_rms_error) "
                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    const double now = impl_->now();
    q.bind(1, key->row).bind(2, result.epoch).bind(3, static_cast<int>(result.status));
    q.bind(4, result.reason).bind(5, result.duration_s).bind(6, result.path_length);
    q.bind(7, static_cast<std::int64_t>(result.views_visited));
    q.bind(8, static_cast<std::int64_t>(result.views_planned)).bind(9, result.mean_utility);
    q.bind(10, result.min_utility).bind(11, result.rms_distance_error);
    q.bind(12, result.adaptive_share).bind(13, now);
    q.bind(14, static_cast<std::int64_t>(result.views_dropped)).bind(15, result.coverage_at_spec);
    q.bind(16, result.mean_gsd_mm).bind(17, result.max_gsd_mm).bind(18, result.settle_time_s);
    q.bind(19, result.steady_rms_error).run();
    if (c.changes() == 0) {
      return refuse(Outcome::kConflict,
                    "a result for assignment " + result.assignment_id + " is stored already");
    }
    for (std::size_t i = 0; i < result.dropped.size(); ++i) {
      const core::DroppedView& v = result.dropped[i];
      Query(c.prepare("INSERT INTO dropped_views (assignment, position, plan_index, reason, "
                      "detail) VALUES (?, ?, ?, ?, ?)"))
          .bind(1, key->row)
          .bind(2, static_cast<std::int64_t>(i))
          .bind(3, static_cast<std::int64_t>(v.plan_index))
          .bind(4, static_cast<int>(v.reason))
          .bind(5, v.detail)
          .run();
    }
    Query(c.prepare("UPDATE assignments SET status = ?, ended_s = ?, reason = ? WHERE id = ?"))
        .bind(1, static_cast<int>(assignment_status_of(result.status)))
        .bind(2, now)
        .bind(3, result.reason)
        .bind(4, key->row)
        .run();
    impl_->event(c, result.robot_id, "assignment.result", "assignment:" + result.assignment_id,
                 std::string(core::to_string(result.status)) +
                     (result.reason.empty() ? "" : ": " + result.reason));
    return {};
  });
}

}  // namespace adit::storage
