#pragma once

#include "adit/core/mission.hpp"
#include "adit/storage/records.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace adit::storage {

/// Why the database could not be used (not an expected outcome: the store stops).
enum class StorageErrorKind {
  kCorrupt,      ///< not a database, malformed, or integrity_check failed
  kNewerSchema,  ///< written by a newer adit: schema version above SqliteStore::kSchemaVersion
  kIo,           ///< cannot open, read or write the file (permissions, disk full, ...)
  kBusy,         ///< another process held the write lock past the busy timeout
  kInternal,     ///< anything else reported by the database engine
};

/// A failure of the database itself; its message says what happened and to which file.
class StorageError : public std::runtime_error {
 public:
  StorageError(StorageErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] StorageErrorKind kind() const { return kind_; }

 private:
  StorageErrorKind kind_;
};

/// How to open the store.
struct StoreOptions {
  /// Database file, created when absent; ":memory:" for a private in-memory database.
  std::filesystem::path path;
  /// Largest map or graph BLOB accepted, bytes (at most SQLite's 1e9 length limit); larger
  /// ones are refused with kTooLarge.
  std::size_t max_blob_bytes{std::size_t{512} << 20};
  /// Read-only connections for queries (>= 1; a ":memory:" database reads on the writer).
  std::size_t read_connections{4};
  /// How long a write waits for a lock held by another connection or process, ms (>= 0).
  int busy_timeout_ms{5000};
  /// Clock for created/updated/event times, seconds; empty: Unix time from system_clock.
  std::function<double()> clock;
};

/// The server's database (SQLite, WAL): maps, tasks, robots, missions, assignments,
/// progress, results, schedules, the audit log, and the history queries over them.
///
/// Every write runs in one `BEGIN IMMEDIATE` transaction on the single writer connection and
/// is durable (`synchronous=FULL`) when the call returns. Queries run on a pool of
/// read-only connections and see the last committed state. Every member function is
/// thread-safe; writes are serialised, queries run concurrently with them and each other.
/// Bad arguments throw std::invalid_argument naming the field; expected outcomes are
/// values; a failure of the database itself throws StorageError.
class SqliteStore {
 public:
  /// Schema version this binary writes (PRAGMA user_version).
  static constexpr int kSchemaVersion = 6;

  /// Opens or creates the database, checks its integrity and upgrades an older schema
  /// (each migration one transaction). Throws StorageError: kCorrupt when the file is not a
  /// sound database, kNewerSchema when it was written by a newer binary, kIo when it cannot
  /// be opened; std::invalid_argument on bad options.
  explicit SqliteStore(StoreOptions options);
  /// Opens `path` with default options; throws like the constructor above.
  explicit SqliteStore(const std::filesystem::path& path);
  ~SqliteStore();
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  /// Schema version of the open database (== kSchemaVersion after opening).
  [[nodiscard]] int schema_version() const;
  /// Runs PRAGMA integrity_check: "ok", or the problems found.
  [[nodiscard]] std::string integrity_check() const;
  /// Writes a consistent copy of the live database to `target` (online backup API) while
  /// writes go on, via "<target>.partial" renamed when complete (a failed backup leaves no
  /// file); throws StorageError on failure, std::invalid_argument if `target` exists.
  void backup_to(const std::filesystem::path& target) const;

  // ---- maps ---------------------------------------------------------------------------

  /// Stores a map version; kConflict unless its version is above the latest stored one,
  /// kTooLarge beyond max_blob_bytes, kNotFound for an unknown provenance mission. Throws
  /// std::invalid_argument on an empty id/format, a checksum that does not match the
  /// bytes, or a non-positive resolution.
  Result<MapVersionInfo> put_map_version(const NewMapVersion& map, std::string_view actor);
  /// The bytes of one map version; throws StorageError(kCorrupt) if they fail the checksum.
  [[nodiscard]] std::optional<core::MapBlob> map_blob(std::string_view map_id,
                                                      std::uint64_t version) const;
  /// The newest version of a map.
  [[nodiscard]] std::optional<MapVersionInfo> latest_map_version(std::string_view map_id) const;
  /// Versions of a map, oldest first.
  [[nodiscard]] PageOf<MapVersionInfo> map_versions(std::string_view map_id, Page page) const;
  /// Ids of all maps, in byte order.
  [[nodiscard]] PageOf<std::string> maps(Page page) const;
  /// Stores the change between two versions; kNotFound if either version is absent,
  /// kConflict if that pair is stored already. Throws std::invalid_argument if from >= to.
  Result<> put_map_change(const MapChange& change);
  /// The stored change from `from_version` to `to_version`.
  [[nodiscard]] std::optional<MapChange> map_change(std::string_view map_id,
                                                    std::uint64_t from_version,
                                                    std::uint64_t to_version) const;
  /// Stores (or replaces) the pathway graph of a map version for a platform; kNotFound for
  /// an unknown map version, kTooLarge beyond max_blob_bytes. Throws std::invalid_argument
  /// on a checksum that does not match.
  Result<> put_pathway_graph(const PathwayGraph& graph);
  /// The pathway graph of a map version for a platform; StorageError(kCorrupt) on checksum.
  [[nodiscard]] std::optional<PathwayGraph> pathway_graph(std::string_view map_id,
                                                          std::uint64_t map_version,
                                                          core::PlatformKind platform) const;

  // ---- tasks --------------------------------------------------------------------------

  /// Stores a task and returns its id; kNotFound for an unknown map. Throws
  /// std::invalid_argument on an invalid ROI polygon, threshold or horizon.
  Result<std::int64_t> add_task(const NewTask& task, std::string_view actor);
  /// A task, deleted or not.
  [[nodiscard]] std::optional<TaskRecord> task(std::int64_t id) const;
  /// Tasks by id; soft-deleted ones only when `include_deleted`.
  [[nodiscard]] PageOf<TaskRecord> tasks(Page page, bool include_deleted = false) const;
  /// Replaces a task's definition (id, status and history kept) and drops its view plans
  /// (they were made for the old ROI), in one transaction; kNotFound if the task is absent or
  /// deleted, or the map is unknown. Throws std::invalid_argument as add_task.
  Result<> update_task(std::int64_t id, const NewTask& task, std::string_view actor);
  /// Changes a task's status; kNotFound if absent or deleted.
  Result<> set_task_status(std::int64_t id, TaskStatus status, std::string_view actor);
  /// Soft-deletes a task (its history stays); kNotFound if absent or already deleted.
  Result<> delete_task(std::int64_t id, std::string_view actor);
  /// Stores (or replaces) the global view plan of a task on a map version for a platform
  /// kind; kNotFound for an unknown task. Throws std::invalid_argument on an empty or
  /// non-finite plan.
  Result<> put_view_plan(std::int64_t task_id, std::uint64_t map_version,
                         core::PlatformKind platform, const core::PoseSequence& poses);
  /// The global view plan of a task on a map version for a platform kind.
  [[nodiscard]] std::optional<ViewPlanRecord> view_plan(std::int64_t task_id,
                                                        std::uint64_t map_version,
                                                        core::PlatformKind platform) const;

  // ---- robots -------------------------------------------------------------------------

  /// Inserts or updates a robot from its announcement (last_seen_s = now). Throws
  /// std::invalid_argument on an empty id or invalid limits.
  Result<> upsert_robot(const core::RobotInfo& info);
  /// Records a robot's last state: last_seen_s = now, its battery (state of charge, [0, 1])
  /// and pose, and its home when none is stored yet (the first pose ever recorded, kept).
  /// kNotFound for a robot never announced. No audit event but when the home is set (this
  /// runs at presence rate). Throws std::invalid_argument on a battery outside [0, 1] or a
  /// non-finite pose.
  Result<> record_robot_seen(std::string_view robot_id, double battery, const core::ViewPose& pose);
  /// A robot.
  [[nodiscard]] std::optional<RobotRecord> robot(std::string_view robot_id) const;
  /// Robots by id.
  [[nodiscard]] PageOf<RobotRecord> robots(Page page) const;

  // ---- missions and assignments -------------------------------------------------------

  /// Stores a mission (status kPlanned) and returns its id; kNotFound for an unknown map
  /// version or task. Throws std::invalid_argument on no tasks or an empty name.
  Result<std::int64_t> create_mission(const NewMission& mission, std::string_view actor);
  /// Sets a mission's status (kRunning sets started_s, an end status ended_s); kNotFound.
  Result<> set_mission_status(std::int64_t id, MissionStatus status, std::string_view actor);
  /// A mission.
  [[nodiscard]] std::optional<MissionRecord> mission(std::int64_t id) const;
  /// Missions created in the query's time range (and with its status), oldest first. Throws
  /// std::invalid_argument on a NaN bound or from_s > to_s.
  [[nodiscard]] PageOf<MissionRecord> missions(const MissionQuery& query, Page page) const;

  /// Stores an assignment (status kPending); kConflict if its id exists, kNotFound for an
  /// unknown mission, task or robot. Throws std::invalid_argument on bad fields.
  Result<> create_assignment(const NewAssignment& assignment, std::string_view actor);
  /// Takes an assignment away: raises its epoch to `new_epoch` and marks it kRevoked;
  /// kStaleEpoch unless `new_epoch` is above the current one; kNotFound.
  Result<> revoke_assignment(std::string_view assignment_id, std::uint64_t new_epoch,
                             std::string_view reason, std::string_view actor);
  /// Re-issues an assignment to `robot_id` under `new_epoch` (status kPending again);
  /// kStaleEpoch unless `new_epoch` is above the current one; kNotFound.
  Result<> reissue_assignment(std::string_view assignment_id, std::uint64_t new_epoch,
                              std::string_view robot_id, std::string_view actor);
  /// An assignment.
  [[nodiscard]] std::optional<AssignmentRecord> assignment(std::string_view assignment_id) const;
  /// Assignments still pending or active (what a restarted server republishes), oldest first.
  [[nodiscard]] PageOf<AssignmentRecord> open_assignments(Page page) const;
  /// Assignments of a mission, by rank then id.
  [[nodiscard]] PageOf<AssignmentRecord> mission_assignments(std::int64_t mission_id,
                                                             Page page) const;

  /// Stores a batch of progress samples in one transaction (the first marks the assignment
  /// kActive). Re-sent (assignment, seq) pairs, stale epochs and unknown assignments are
  /// counted and skipped. Throws std::invalid_argument on a non-finite pose.
  ProgressBatchResult append_progress(std::span<const core::ProgressSample> samples);
  /// Stores the result of an assignment, with its dropped views, and ends it, in one
  /// transaction; kStaleEpoch for an older epoch, kNotFound for an unknown assignment,
  /// kConflict if a result is stored already or the task id differs. Throws
  /// std::invalid_argument when views_dropped differs from dropped.size() or a reason is
  /// not a core::DropReason.
  Result<> record_result(const core::TaskResult& result);

  // ---- schedules ----------------------------------------------------------------------

  /// Stores a schedule (enabled) and returns its id; kNotFound for an unknown map or a task
  /// that does not exist or is deleted (the id named). Throws std::invalid_argument on an
  /// empty name or spec or map id, or a non-finite next_due_s. The spec is stored verbatim:
  /// parsing it is the caller's (adit::server::Recurrence).
  Result<std::int64_t> add_schedule(const NewSchedule& schedule, std::string_view actor);
  /// A schedule, deleted or not.
  [[nodiscard]] std::optional<ScheduleRecord> schedule(std::int64_t id) const;
  /// Schedules by id; soft-deleted ones only when `include_deleted`.
  [[nodiscard]] PageOf<ScheduleRecord> schedules(Page page, bool include_deleted = false) const;
  /// Records that a schedule ran as `mission_id` at `ran_s` and is next due at `next_due_s`,
  /// in one transaction with its event; kNotFound for an unknown or deleted schedule or an
  /// unknown mission. Throws std::invalid_argument on a non-finite time.
  Result<> record_schedule_run(std::int64_t id, std::int64_t mission_id, double ran_s,
                               double next_due_s);
  /// Enables or disables a schedule; kNotFound if absent or deleted.
  Result<> set_schedule_enabled(std::int64_t id, bool enabled, std::string_view actor);
  /// Soft-deletes a schedule (it never runs again; its record stays); kNotFound if absent or
  /// already deleted.
  Result<> delete_schedule(std::int64_t id, std::string_view actor);

  // ---- audit log ----------------------------------------------------------------------

  /// Appends an event (every other write of this class but append_progress and
  /// record_robot_seen appends its own); returns its id. Throws std::invalid_argument on an empty
  /// actor or action.
  std::int64_t append_event(std::string_view actor, std::string_view action,
                            std::string_view subject, std::string_view detail);
  /// Events in [from_s, to_s], oldest first.
  [[nodiscard]] PageOf<Event> events(double from_s, double to_s, Page page) const;

  // ---- history ------------------------------------------------------------------------

  /// Every run of a task, newest first (created_s, then assignment id, descending), each
  /// result with its dropped views.
  [[nodiscard]] PageOf<TaskRun> task_runs(std::int64_t task_id, Page page) const;
  /// A robot's runs, newest first; only the ones that did not complete when `failures_only`.
  [[nodiscard]] PageOf<TaskRun> robot_runs(std::string_view robot_id, bool failures_only,
                                           Page page) const;
  /// The view poses dropped in every run of a task, by plan index, then by when the run's
  /// result was stored: which poses of the plan keep being given up on, and why.
  [[nodiscard]] PageOf<DroppedViewHit> task_dropped_views(std::int64_t task_id, Page page) const;
  /// Progress samples of every run of a task with stamp_s in [from_s, to_s], by time
  /// (then storage order): the task's measures as a time series. Throws
  /// std::invalid_argument on a NaN bound or from_s > to_s.
  [[nodiscard]] PageOf<core::ProgressSample> task_series(std::int64_t task_id, double from_s,
                                                         double to_s, Page page) const;
  /// Progress samples of one assignment, by seq.
  [[nodiscard]] PageOf<core::ProgressSample> assignment_progress(std::string_view assignment_id,
                                                                 Page page) const;
  /// Samples ("views") whose positions lie in the query's region with stamp_s in its time
  /// range, by time (then storage order).
  [[nodiscard]] PageOf<ViewHit> views_in(const SpatialQuery& query, Page page) const;
  /// Runs with at least one sample in the query's region and time range, by first match.
  [[nodiscard]] PageOf<RunHit> runs_in(const SpatialQuery& query, Page page) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adit::storage
