#include "schema.hpp"

#include <array>
#include <string>

namespace adit::storage::internal {
namespace {

// Migration k (1-based) takes a database from user_version k-1 to k. Never edit a released
// migration: add a new one (and its fixture in tests/storage/fixtures/).
constexpr const char* kMigration1 = R"sql(
PRAGMA application_id = 1094994260;
CREATE TABLE maps (
  map_id TEXT PRIMARY KEY,
  created_s REAL NOT NULL
);
CREATE TABLE map_versions (
  id INTEGER PRIMARY KEY,
  map_id TEXT NOT NULL REFERENCES maps(map_id),
  version INTEGER NOT NULL,
  format TEXT NOT NULL,
  resolution REAL NOT NULL,
  checksum INTEGER NOT NULL,
  size_bytes INTEGER NOT NULL,
  source_file TEXT NOT NULL,
  source_mission INTEGER REFERENCES missions(id),
  created_s REAL NOT NULL,
  bytes BLOB NOT NULL,
  UNIQUE (map_id, version)
);
CREATE TABLE pathway_graphs (
  map_version_id INTEGER NOT NULL REFERENCES map_versions(id),
  platform INTEGER NOT NULL,
  format TEXT NOT NULL,
  checksum INTEGER NOT NULL,
  created_s REAL NOT NULL,
  bytes BLOB NOT NULL,
  PRIMARY KEY (map_version_id, platform)
);
CREATE TABLE tasks (
  id INTEGER PRIMARY KEY,
  map_id TEXT NOT NULL REFERENCES maps(map_id),
  name TEXT NOT NULL,
  roi BLOB NOT NULL,
  alpha_deg REAL NOT NULL,
  beta_deg REAL NOT NULL,
  d_view REAL NOT NULL,
  gamma_h REAL NOT NULL,
  gamma_v REAL NOT NULL,
  priority INTEGER NOT NULL,
  platform INTEGER,
  deviation_threshold REAL NOT NULL,
  horizon INTEGER NOT NULL,
  status INTEGER NOT NULL,
  deleted_s REAL,
  created_s REAL NOT NULL,
  updated_s REAL NOT NULL
);
CREATE TABLE view_plans (
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  map_version INTEGER NOT NULL,
  created_s REAL NOT NULL,
  poses BLOB NOT NULL,
  PRIMARY KEY (task_id, map_version)
);
CREATE TABLE robots (
  robot_id TEXT PRIMARY KEY,
  platform INTEGER NOT NULL,
  camera_z_min REAL NOT NULL,
  camera_z_max REAL NOT NULL,
  max_speed REAL NOT NULL,
  max_accel REAL NOT NULL,
  max_yaw_rate REAL NOT NULL,
  radius REAL NOT NULL,
  height REAL NOT NULL,
  sensors TEXT NOT NULL,
  software_version TEXT NOT NULL,
  first_seen_s REAL NOT NULL,
  last_seen_s REAL NOT NULL
);
CREATE TABLE missions (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  map_id TEXT NOT NULL,
  map_version INTEGER NOT NULL,
  status INTEGER NOT NULL,
  requested_by TEXT NOT NULL,
  created_s REAL NOT NULL,
  started_s REAL,
  ended_s REAL,
  FOREIGN KEY (map_id, map_version) REFERENCES map_versions(map_id, version)
);
CREATE INDEX missions_created ON missions(created_s, id);
CREATE INDEX missions_status ON missions(status, created_s, id);
CREATE TABLE mission_tasks (
  mission_id INTEGER NOT NULL REFERENCES missions(id),
  position INTEGER NOT NULL,
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  PRIMARY KEY (mission_id, position)
) WITHOUT ROWID;
CREATE TABLE assignments (
  id INTEGER PRIMARY KEY,
  assignment_id TEXT NOT NULL UNIQUE,
  mission_id INTEGER NOT NULL REFERENCES missions(id),
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  robot_id TEXT NOT NULL REFERENCES robots(robot_id),
  epoch INTEGER NOT NULL,
  rank INTEGER NOT NULL,
  distance REAL NOT NULL,
  status INTEGER NOT NULL,
  created_s REAL NOT NULL,
  started_s REAL,
  ended_s REAL,
  reason TEXT NOT NULL
);
CREATE INDEX assignments_task ON assignments(task_id, created_s, id);
CREATE INDEX assignments_robot ON assignments(robot_id, created_s, id);
CREATE INDEX assignments_mission ON assignments(mission_id, rank, id);
CREATE INDEX assignments_status ON assignments(status, id);
CREATE TABLE progress (
  id INTEGER PRIMARY KEY,
  assignment INTEGER NOT NULL REFERENCES assignments(id),
  task_id INTEGER NOT NULL,
  epoch INTEGER NOT NULL,
  seq INTEGER NOT NULL,
  stamp_s REAL NOT NULL,
  phase INTEGER NOT NULL,
  x REAL NOT NULL,
  y REAL NOT NULL,
  z REAL NOT NULL,
  yaw REAL NOT NULL,
  mode INTEGER NOT NULL,
  gamma_s REAL,
  viewing_distance REAL,
  viewing_distance_error REAL,
  utility REAL,
  rmse_before REAL,
  rmse_after REAL,
  views_visited INTEGER NOT NULL,
  views_planned INTEGER NOT NULL,
  path_length REAL,
  UNIQUE (assignment, seq)
);
CREATE INDEX progress_task_time ON progress(task_id, stamp_s, id);
CREATE TABLE results (
  assignment INTEGER PRIMARY KEY REFERENCES assignments(id),
  epoch INTEGER NOT NULL,
  status INTEGER NOT NULL,
  reason TEXT NOT NULL,
  duration_s REAL,
  path_length REAL,
  views_visited INTEGER NOT NULL,
  views_planned INTEGER NOT NULL,
  mean_utility REAL,
  min_utility REAL,
  rms_distance_error REAL,
  adaptive_share REAL,
  recorded_s REAL NOT NULL
);
CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  stamp_s REAL NOT NULL,
  actor TEXT NOT NULL,
  action TEXT NOT NULL,
  subject TEXT NOT NULL,
  detail TEXT NOT NULL
);
CREATE INDEX events_time ON events(stamp_s, id);
)sql";

// v2: spatial index of progress and the change summaries between map versions. Progress is
// indexed by segments: up to kSegmentRows consecutive samples of one assignment, whose
// bounding box in (x, y, z, time) goes into an R*Tree (one entry per segment keeps ingest
// cheap; queries test each sample of a matching segment exactly). The SQL below builds the
// segments of rows stored under v1.
constexpr const char* kMigration2 = R"sql(
CREATE TABLE progress_segments (
  id INTEGER PRIMARY KEY,
  assignment INTEGER NOT NULL REFERENCES assignments(id),
  first_id INTEGER NOT NULL,
  last_id INTEGER NOT NULL
);
CREATE VIRTUAL TABLE progress_rtree USING rtree(id, min_x, max_x, min_y, max_y, min_z, max_z,
                                                min_t, max_t);
WITH numbered AS (
  SELECT id, assignment,
         (row_number() OVER (PARTITION BY assignment ORDER BY id) - 1) / 64 AS chunk
  FROM progress)
INSERT INTO progress_segments (assignment, first_id, last_id)
  SELECT assignment, min(id), max(id) FROM numbered GROUP BY assignment, chunk ORDER BY min(id);
INSERT INTO progress_rtree
  SELECT g.id, min(p.x), max(p.x), min(p.y), max(p.y), min(p.z), max(p.z), min(p.stamp_s),
         max(p.stamp_s)
  FROM progress_segments g JOIN progress p
    ON p.id BETWEEN g.first_id AND g.last_id AND p.assignment = g.assignment
  GROUP BY g.id;
CREATE TABLE map_changes (
  from_version_id INTEGER NOT NULL REFERENCES map_versions(id),
  to_version_id INTEGER NOT NULL REFERENCES map_versions(id),
  added INTEGER NOT NULL,
  removed INTEGER NOT NULL,
  changed INTEGER NOT NULL,
  regions BLOB NOT NULL,
  PRIMARY KEY (from_version_id, to_version_id)
);
)sql";

// v3: dropped view poses. Progress and results carry a views_dropped count (rows stored
// before v3 read 0: their results' reason text says what was dropped), and each result's
// dropped views - plan index, reason (core::DropReason) and detail, in the order dropped -
// go into dropped_views, written in the result's transaction.
constexpr const char* kMigration3 = R"sql(
ALTER TABLE progress ADD COLUMN views_dropped INTEGER NOT NULL DEFAULT 0;
ALTER TABLE results ADD COLUMN views_dropped INTEGER NOT NULL DEFAULT 0;
CREATE TABLE dropped_views (
  assignment INTEGER NOT NULL REFERENCES results(assignment),
  position INTEGER NOT NULL,
  plan_index INTEGER NOT NULL,
  reason INTEGER NOT NULL,
  detail TEXT NOT NULL,
  PRIMARY KEY (assignment, position)
) WITHOUT ROWID;
)sql";

// v4: what adit-server keeps. View plans per platform kind (primary key task, map version,
// platform; rows stored before v4 were planned for the ground robot the dispatcher served
// and read as core::PlatformKind::kGround); each robot's last battery and pose and its home
// (the first pose recorded); recurring missions (schedules, with their task list in
// schedule_tasks: none means every active task of the map at run time).
constexpr const char* kMigration4 = R"sql(
ALTER TABLE view_plans RENAME TO view_plans_v3;
CREATE TABLE view_plans (
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  map_version INTEGER NOT NULL,
  platform INTEGER NOT NULL,
  created_s REAL NOT NULL,
  poses BLOB NOT NULL,
  PRIMARY KEY (task_id, map_version, platform)
);
INSERT INTO view_plans (task_id, map_version, platform, created_s, poses)
  SELECT task_id, map_version, 0, created_s, poses FROM view_plans_v3;
DROP TABLE view_plans_v3;
ALTER TABLE robots ADD COLUMN battery REAL;
ALTER TABLE robots ADD COLUMN pose_x REAL;
ALTER TABLE robots ADD COLUMN pose_y REAL;
ALTER TABLE robots ADD COLUMN pose_z REAL;
ALTER TABLE robots ADD COLUMN pose_yaw REAL;
ALTER TABLE robots ADD COLUMN home_x REAL;
ALTER TABLE robots ADD COLUMN home_y REAL;
ALTER TABLE robots ADD COLUMN home_z REAL;
ALTER TABLE robots ADD COLUMN home_yaw REAL;
CREATE TABLE schedules (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  spec TEXT NOT NULL,
  map_id TEXT NOT NULL REFERENCES maps(map_id),
  created_by TEXT NOT NULL,
  enabled INTEGER NOT NULL,
  next_due_s REAL NOT NULL,
  last_run_s REAL,
  last_mission INTEGER REFERENCES missions(id),
  created_s REAL NOT NULL,
  deleted_s REAL
);
CREATE TABLE schedule_tasks (
  schedule_id INTEGER NOT NULL REFERENCES schedules(id),
  position INTEGER NOT NULL,
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  PRIMARY KEY (schedule_id, position)
) WITHOUT ROWID;
)sql";

// v5: the spatial index of progress holds each segment's assignment and row range itself
// (R*Tree auxiliary columns), so a spatial query reads them with the bounds, without a
// lookup per segment: progress_segments and the R*Tree become one table, progress_index.
// The bounds move over as stored (already 32-bit, rounded outwards).
constexpr const char* kMigration5 = R"sql(
CREATE VIRTUAL TABLE progress_index USING rtree(id, min_x, max_x, min_y, max_y, min_z, max_z,
                                                min_t, max_t, +assignment, +first_id,
                                                +last_id);
INSERT INTO progress_index
  SELECT t.id, t.min_x, t.max_x, t.min_y, t.max_y, t.min_z, t.max_z, t.min_t, t.max_t,
         g.assignment, g.first_id, g.last_id
  FROM progress_rtree t JOIN progress_segments g ON g.id = t.id;
DROP TABLE progress_rtree;
DROP TABLE progress_segments;
)sql";

// v6: inspection quality (issue 17). Progress says whether its tick took a view (rows stored
// before v6 read as taking one when inspecting: every inspecting tick counted then), the
// coverage at spec so far and the view's GSD; results the coverage at spec, the mean and
// largest GSD, the settle time and the steady RMS error. Rows stored before v6 read NULL for
// these: NaN, not measured. The index of a task's runs covers every assignment column a run
// page reads (no look-up of the assignment row per run: history queries, issue 13).
constexpr const char* kMigration6 = R"sql(
DROP INDEX assignments_task;
CREATE INDEX assignments_task ON assignments(task_id, created_s, id, assignment_id, mission_id,
  robot_id, epoch, rank, distance, status, started_s, ended_s, reason);
ALTER TABLE progress ADD COLUMN taking_view INTEGER NOT NULL DEFAULT 0;
UPDATE progress SET taking_view = 1 WHERE phase = 2;
ALTER TABLE progress ADD COLUMN coverage REAL;
ALTER TABLE progress ADD COLUMN gsd_mm REAL;
ALTER TABLE results ADD COLUMN coverage_at_spec REAL;
ALTER TABLE results ADD COLUMN mean_gsd_mm REAL;
ALTER TABLE results ADD COLUMN max_gsd_mm REAL;
ALTER TABLE results ADD COLUMN settle_time_s REAL;
ALTER TABLE results ADD COLUMN steady_rms_error REAL;
)sql";

constexpr std::array<const char*, SqliteStore::kSchemaVersion> kMigrations{
    kMigration1, kMigration2, kMigration3, kMigration4, kMigration5, kMigration6};

[[noreturn]] void refuse(StorageErrorKind kind, const std::string& why) {
  throw StorageError(kind, why);
}

}  // namespace

void open_schema(Connection& writer, bool wal) {
  std::int64_t application_id = 0;
  std::int64_t version = 0;
  try {
    // The first read of the header: a file that is not a database fails here.
    application_id = writer.scalar("PRAGMA application_id");
    version = writer.scalar("PRAGMA user_version");
  } catch (const StorageError& e) {
    refuse(e.kind(), e.what());
  }
  if (application_id != 0 && application_id != kApplicationId) {
    refuse(StorageErrorKind::kCorrupt, "it belongs to another application (application_id " +
                                           std::to_string(application_id) + ")");
  }
  if (version > SqliteStore::kSchemaVersion) {
    refuse(StorageErrorKind::kNewerSchema, "its schema version " + std::to_string(version) +
                                               " is newer than this binary supports (" +
                                               std::to_string(SqliteStore::kSchemaVersion) +
                                               "); upgrade adit to open it");
  }
  if (version < 0) {
    refuse(StorageErrorKind::kCorrupt,
           "its schema version " + std::to_string(version) + " is invalid");
  }
  if (version == 0 && writer.scalar("SELECT count(*) FROM sqlite_master") > 0) {
    refuse(StorageErrorKind::kCorrupt,
           "it holds tables but no adit schema version: not an adit database");
  }
  if (wal) {
    Query q(writer.prepare("PRAGMA journal_mode=WAL"));
    if (!q.step() || q.text(0) != "wal") {
      refuse(StorageErrorKind::kIo, "cannot switch it to WAL journal mode");
    }
  }
  if (version > 0) {
    std::string problems;
    try {
      Query q(writer.prepare("PRAGMA integrity_check"));
      while (q.step()) {
        const std::string line = q.text(0);
        if (line != "ok") problems += (problems.empty() ? "" : "; ") + line;
      }
    } catch (const StorageError& e) {
      refuse(StorageErrorKind::kCorrupt,
             std::string("integrity_check could not complete: ") + e.what());
    }
    if (!problems.empty()) {
      refuse(StorageErrorKind::kCorrupt,
             "integrity_check failed: " + problems.substr(0, 2000) + " (restore it from a backup)");
    }
  }
  for (auto v = version; v < SqliteStore::kSchemaVersion; ++v) {
    Transaction tx(writer);
    writer.exec(kMigrations[static_cast<std::size_t>(v)]);
    writer.exec("PRAGMA user_version = " + std::to_string(v + 1));
    tx.commit();
  }
}

}  // namespace adit::storage::internal
