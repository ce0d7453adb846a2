#include "adit/storage/sqlite_store.hpp"

#include "store_impl.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace adit::storage {

using internal::Connection;
using internal::Query;
using internal::refuse;

namespace {

constexpr const char* kScheduleColumns =
    "id, name, spec, map_id, created_by, enabled, next_due_s, last_run_s, last_mission, "
    "created_s, deleted_s";

ScheduleRecord schedule_row(Connection& c, const Query& q) {
  ScheduleRecord r;
  r.id = q.int64(0);
  r.schedule.name = q.text(1);
  r.schedule.spec = q.text(2);
  r.schedule.map_id = q.text(3);
  r.schedule.created_by = q.text(4);
  r.enabled = q.integer(5) != 0;
  r.schedule.next_due_s = q.real(6);
  r.last_run_s = q.opt_real(7);
  if (!q.is_null(8)) r.last_mission = q.int64(8);
  r.created_s = q.real(9);
  r.deleted_s = q.opt_real(10);
  Query t(c.prepare("SELECT task_id FROM schedule_tasks WHERE schedule_id = ? ORDER BY position"));
  t.bind(1, r.id);
  while (t.step()) r.schedule.task_ids.push_back(t.int64(0));
  return r;
}

void require_time(double t, std::string_view field) {
  if (!std::isfinite(t)) throw std::invalid_argument(std::string(field) + " must be finite (s)");
}

std::string subject(std::int64_t id) { return "schedule:" + std::to_string(id); }

Result<> schedule_not_found(std::int64_t id) {
  return refuse(Outcome::kNotFound, "schedule " + std::to_string(id) + " not found");
}

}  // namespace

Result<std::int64_t> SqliteStore::add_schedule(const NewSchedule& schedule,
                                               std::string_view actor) {
  internal::require_text(schedule.name, "NewSchedule.name");
  internal::require_text(schedule.spec, "NewSchedule.spec");
  internal::require_text(schedule.map_id, "NewSchedule.map_id");
  require_time(schedule.next_due_s, "NewSchedule.next_due_s");
  if (std::set(schedule.task_ids.begin(), schedule.task_ids.end()).size() !=
      schedule.task_ids.size()) {
    throw std::invalid_argument("NewSchedule.task_ids must not repeat a task");
  }
  return impl_->write([&](Connection& c) -> Result<std::int64_t> {
    if (!Query(c.prepare("SELECT 1 FROM maps WHERE map_id = ?")).bind(1, schedule.map_id).step()) {
      return refuse<std::int64_t>(Outcome::kNotFound, "map " + schedule.map_id + " not found");
    }
    for (const auto id : schedule.task_ids) {
      Query t(c.prepare("SELECT map_id FROM tasks WHERE id = ? AND deleted_s IS NULL"));
      if (!t.bind(1, id).step()) {
        return refuse<std::int64_t>(Outcome::kNotFound,
                                    "task " + std::to_string(id) + " not found (or deleted)");
      }
      if (t.text(0) != schedule.map_id) {
        return refuse<std::int64_t>(
            Outcome::kConflict,
            "task " + std::to_string(id) + " is on map " + t.text(0) + ", not " + schedule.map_id);
      }
    }
    Query(c.prepare("INSERT INTO schedules (name, spec, map_id, created_by, enabled, next_due_s, "
                    "created_s) VALUES (?, ?, ?, ?, 1, ?, ?)"))
        .bind(1, schedule.name)
        .bind(2, schedule.spec)
        .bind(3, schedule.map_id)
        .bind(4, schedule.created_by)
        .bind(5, schedule.next_due_s)
        .bind(6, impl_->now())
        .run();
    Result<std::int64_t> r;
    r.value = c.last_insert_id();
    int position = 0;
    for (const auto id : schedule.task_ids) {
      Query(
          c.prepare("INSERT INTO schedule_tasks (schedule_id, position, task_id) VALUES (?, ?, ?)"))
          .bind(1, r.value)
          .bind(2, position++)
          .bind(3, id)
          .run();
    }
    impl_->event(
        c, actor, "schedule.add", subject(r.value),
        schedule.name + ": " + schedule.spec + " on map " + schedule.map_id + ", " +
            (schedule.task_ids.empty() ? std::string("every active task")
                                       : std::to_string(schedule.task_ids.size()) + " tasks"));
    return r;
  });
}

std::optional<ScheduleRecord> SqliteStore::schedule(std::int64_t id) const {
  static const std::string sql =
      std::string("SELECT ") + kScheduleColumns + " FROM schedules WHERE id = ?";
  return impl_->read([&](Connection& c) -> std::optional<ScheduleRecord> {
    Query q(c.prepare(sql.c_str()));
    if (!q.bind(1, id).step()) return std::nullopt;
    return schedule_row(c, q);
  });
}

PageOf<ScheduleRecord> SqliteStore::schedules(Page page, bool include_deleted) const {
  static constexpr internal::Keyset key{"schedules", "id", "i"};
  static const auto sql =
      internal::paged_sql(key, kScheduleColumns, "schedules", "?1 OR deleted_s IS NULL", 2);
  const auto cursor = internal::check_page(page, key);
  return impl_->read([&](Connection& c) {
    Query q(c.prepare(sql.get(cursor)));
    q.bind(1, include_deleted ? 1 : 0);
    internal::bind_page(q, 2, page, cursor);
    return internal::collect<ScheduleRecord>(q, page, key,
                                             [&](const Query& r) { return schedule_row(c, r); });
  });
}

Result<> SqliteStore::record_schedule_run(std::int64_t id, std::int64_t mission_id, double ran_s,
                                          double next_due_s) {
  require_time(ran_s, "schedule run time ran_s");
  require_time(next_due_s, "schedule next_due_s");
  return impl_->write([&](Connection& c) -> Result<> {
    if (!Query(c.prepare("SELECT 1 FROM missions WHERE id = ?")).bind(1, mission_id).step()) {
      return refuse(Outcome::kNotFound, "mission " + std::to_string(mission_id) + " not found");
    }
    Query(c.prepare("UPDATE schedules SET last_run_s = ?, last_mission = ?, next_due_s = ? "
                    "WHERE id = ? AND deleted_s IS NULL"))
        .bind(1, ran_s)
        .bind(2, mission_id)
        .bind(3, next_due_s)
        .bind(4, id)
        .run();
    if (c.changes() == 0) return schedule_not_found(id);
    impl_->event(c, "server", "schedule.run", subject(id),
                 "mission " + std::to_string(mission_id) + " at " + std::to_string(ran_s) +
                     ", next due " + std::to_string(next_due_s));
    return {};
  });
}

Result<> SqliteStore::set_schedule_enabled(std::int64_t id, bool enabled, std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    Query(c.prepare("UPDATE schedules SET enabled = ? WHERE id = ? AND deleted_s IS NULL"))
        .bind(1, enabled ? 1 : 0)
        .bind(2, id)
        .run();
    if (c.changes() == 0) return schedule_not_found(id);
    impl_->event(c, actor, enabled ? "schedule.enable" : "schedule.disable", subject(id), "");
    return {};
  });
}

Result<> SqliteStore::delete_schedule(std::int64_t id, std::string_view actor) {
  return impl_->write([&](Connection& c) -> Result<> {
    Query(c.prepare("UPDATE schedules SET deleted_s = ? WHERE id = ? AND deleted_s IS NULL"))
        .bind(1, impl_->now())
        .bind(2, id)
        .run();
    if (c.changes() == 0) return schedule_not_found(id);
    impl_->event(c, actor, "schedule.delete", subject(id), "");
    return {};
  });
}

}  // namespace adit::storage
