#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

// Storage-side records: what the database keeps beyond the core domain records, the
// outcomes of writes and the shapes of history queries. Plain values; times are seconds
// on the caller's clock (the server uses Unix time), lengths metres.

namespace adit::storage {

/// Expected outcome of a write: values, never exceptions (STYLE.md, errors 2).
enum class Outcome {
  kOk,          ///< stored
  kNotFound,    ///< a referenced record (map, task, mission, robot, assignment) is absent
  kConflict,    ///< the record exists already or the change contradicts what is stored
  kStaleEpoch,  ///< carries an epoch older than the assignment's current one
  kTooLarge,    ///< a BLOB exceeds StoreOptions::max_blob_bytes
};

/// Stable lower-case name ("ok", "not_found", "conflict", "stale_epoch", "too_large").
[[nodiscard]] std::string_view to_string(Outcome v);

/// Result of a write: the outcome, a value when kOk, and a human-readable reason otherwise.
template <typename T = std::monostate>
struct Result {
  Outcome outcome{Outcome::kOk};
  T value{};
  std::string reason;  ///< empty when kOk
  [[nodiscard]] bool ok() const { return outcome == Outcome::kOk; }
};

/// One page of a list (every list has a stable order): `limit` items after the cursor
/// `after` (keyset paging: the `next` of the page before), or after skipping `offset` items.
struct Page {
  static constexpr std::size_t kMaxLimit = 10000;
  Page() = default;
  /// `limit` items after skipping `skip`, or (with a non-empty `cursor`, `skip` 0) after it.
  Page(std::size_t skip, std::size_t max_items, std::string cursor = {})
      : offset(skip), limit(max_items), after(std::move(cursor)) {}
  std::size_t offset{0};   ///< items to skip; must be 0 with a cursor, else std::invalid_argument
  std::size_t limit{100};  ///< 1..kMaxLimit, else std::invalid_argument
  /// Cursor: the `next` of the page before, from the same query; empty: from the start. A
  /// text the store did not make for that query throws std::invalid_argument.
  std::string after;
};

/// Items of one page, whether more follow, and the cursor to the next page.
template <typename T>
struct PageOf {
  std::vector<T> items;
  bool more{false};  ///< true when a later page holds further items
  /// When `more`: the cursor after the last item (pass it as Page::after); empty otherwise.
  /// Printable, URL-safe ([A-Za-z0-9_.~-]); opaque to callers.
  std::string next;
};

// ---- maps -------------------------------------------------------------------------------

/// Where a map version came from: an imported file or the mission whose robots observed it.
struct MapProvenance {
  std::string imported_file;            ///< path or name of the imported file; empty if none
  std::optional<std::int64_t> mission;  ///< mission that observed it; nullopt if imported
};

/// A map version to store: the serialised map plus its resolution and provenance.
struct NewMapVersion {
  core::MapBlob blob;      ///< map_id, version (> latest stored), format, bytes, checksum
  double resolution{0.1};  ///< voxel edge, m (> 0)
  MapProvenance provenance;
};

/// What is known about one stored map version (without its bytes).
struct MapVersionInfo {
  std::string map_id;
  std::uint64_t version{0};
  std::string format;
  double resolution{0.0};
  std::uint64_t checksum{0};
  std::uint64_t size_bytes{0};
  MapProvenance provenance;
  double created_s{0.0};
};

/// An axis-aligned box in the world frame, m.
struct Box {
  core::Vec3 min{core::Vec3::Zero()};
  core::Vec3 max{core::Vec3::Zero()};
};

/// The change between two versions of a map, as computed by the mapping library and stored
/// verbatim: voxel counts and the regions where the map changed.
struct MapChange {
  std::string map_id;
  std::uint64_t from_version{0};
  std::uint64_t to_version{0};
  std::uint64_t added{0};    ///< voxels occupied in `to` but not in `from`
  std::uint64_t removed{0};  ///< voxels occupied in `from` but not in `to`
  std::uint64_t changed{0};  ///< voxels whose state changed otherwise
  std::vector<Box> regions;  ///< where the changes lie
};

/// A pathway graph of one map version for one platform kind (serialised by the mapping
/// library; stored as a BLOB).
struct PathwayGraph {
  std::string map_id;
  std::uint64_t map_version{0};
  core::PlatformKind platform{core::PlatformKind::kGround};
  std::string format;  ///< serialisation format name, e.g. "adit-graph-1"
  std::vector<std::uint8_t> bytes;
  std::uint64_t checksum{0};  ///< core::checksum64 of `bytes`
};

// ---- tasks ------------------------------------------------------------------------------

/// Lifecycle of a task.
enum class TaskStatus { kActive, kSuspended, kRetired };
/// Stable lower-case name.
[[nodiscard]] std::string_view to_string(TaskStatus v);

/// A task to store: an ROI on a map with its inspection parameters.
struct NewTask {
  std::string map_id;
  std::string name;                            ///< operator's label, stored verbatim
  std::vector<core::Vec3> roi;                 ///< validated by core::Polygon
  core::CameraModel camera;                    ///< FOVs, viewing distance, overlaps
  int priority{0};                             ///< larger first
  std::optional<core::PlatformKind> platform;  ///< required platform; nullopt: any
  double deviation_threshold{0.5};             ///< Gamma_t, (0, 1)
  int horizon{8};                              ///< N, >= 1
};

/// A stored task.
struct TaskRecord {
  std::int64_t id{0};
  NewTask task;
  TaskStatus status{TaskStatus::kActive};
  std::optional<double> deleted_s;  ///< set when soft-deleted
  double created_s{0.0};
  double updated_s{0.0};
};

/// A global view plan of a task computed on one map version for one platform kind.
struct ViewPlanRecord {
  std::int64_t task_id{0};
  std::uint64_t map_version{0};
  core::PlatformKind platform{core::PlatformKind::kGround};
  core::PoseSequence poses;
  double created_s{0.0};
};

// ---- robots, missions, assignments ------------------------------------------------------

/// A robot as last announced, with when it was first and last seen and its last state.
struct RobotRecord {
  core::RobotInfo info;
  double first_seen_s{0.0};
  double last_seen_s{0.0};
  std::optional<double> battery;       ///< last state of charge, [0, 1]; nullopt: never seen
  std::optional<core::ViewPose> pose;  ///< last pose seen; nullopt: never seen
  std::optional<core::ViewPose> home;  ///< the first pose ever recorded, kept
};

/// Lifecycle of a mission.
enum class MissionStatus { kPlanned, kRunning, kCompleted, kAborted, kFailed };
/// Stable lower-case name.
[[nodiscard]] std::string_view to_string(MissionStatus v);

/// A mission to store: a set of tasks on one map version.
struct NewMission {
  std::string name;
  std::string map_id;
  std::uint64_t map_version{0};
  std::vector<std::int64_t> task_ids;  ///< at least one; each must exist and not be deleted
  std::string requested_by;            ///< operator or system that asked for it
};

/// A stored mission.
struct MissionRecord {
  std::int64_t id{0};
  NewMission mission;
  MissionStatus status{MissionStatus::kPlanned};
  double created_s{0.0};
  std::optional<double> started_s;
  std::optional<double> ended_s;
};

/// Lifecycle of an assignment.
enum class AssignmentStatus {
  kPending,      ///< dispatched, not yet reported on
  kActive,       ///< the robot reports progress
  kCompleted,    ///< result kCompleted
  kUnreachable,  ///< result kUnreachable
  kAborted,      ///< result kAborted
  kFailed,       ///< result kFailed
  kRefused,      ///< result kRefused
  kRevoked,      ///< taken away by the server
};
/// Stable lower-case name.
[[nodiscard]] std::string_view to_string(AssignmentStatus v);
/// The assignment status that a task result of `status` ends in.
[[nodiscard]] AssignmentStatus assignment_status_of(core::ResultStatus status);

/// An assignment to store: which robot runs which task of which mission.
struct NewAssignment {
  std::string assignment_id;  ///< unique, chosen by the server
  std::int64_t mission_id{0};
  std::int64_t task_id{0};
  std::string robot_id;
  std::uint64_t epoch{1};            ///< fencing token, >= 1
  int rank{0};                       ///< position in the allocation order, >= 0
  double traversable_distance{0.0};  ///< m, >= 0 and finite
};

/// A stored assignment.
struct AssignmentRecord {
  NewAssignment assignment;
  AssignmentStatus status{AssignmentStatus::kPending};
  double created_s{0.0};
  std::optional<double> started_s;  ///< first progress
  std::optional<double> ended_s;    ///< result recorded or revoked
  std::string reason;               ///< why it ended other than completed; verbatim
};

/// What a batch of progress samples did.
struct ProgressBatchResult {
  std::size_t stored{0};      ///< new rows
  std::size_t duplicates{0};  ///< (assignment, seq) already stored: ignored (re-sends)
  std::size_t stale{0};       ///< epoch older than the assignment's: ignored
  std::size_t unknown{0};     ///< no such assignment: ignored
};

// ---- schedules --------------------------------------------------------------------------

/// A recurring mission to store: which tasks of which map to inspect, and when.
struct NewSchedule {
  std::string name;                    ///< operator's label, non-empty, stored verbatim
  std::string spec;                    ///< recurrence, e.g. "every day at 06:00"; non-empty
  std::string map_id;                  ///< must exist
  std::vector<std::int64_t> task_ids;  ///< each must exist, not deleted; empty: every active
                                       ///< task of the map at run time
  std::string created_by;              ///< operator or system that asked for it
  double next_due_s{0.0};              ///< first run, s on the caller's clock; finite
};

/// A stored schedule.
struct ScheduleRecord {
  std::int64_t id{0};
  NewSchedule schedule;  ///< next_due_s is the current one (record_schedule_run moves it)
  bool enabled{true};
  std::optional<double> last_run_s;
  std::optional<std::int64_t> last_mission;  ///< mission of the last run
  double created_s{0.0};
  std::optional<double> deleted_s;  ///< set when soft-deleted
};

// ---- events -----------------------------------------------------------------------------

/// One audit-log entry: who or what changed what, when.
struct Event {
  std::int64_t id{0};
  double stamp_s{0.0};
  std::string actor;    ///< operator name, robot id or "server"
  std::string action;   ///< e.g. "task.add", "mission.status"
  std::string subject;  ///< id of what changed, e.g. "task:12"
  std::string detail;   ///< free text, verbatim
};

// ---- history queries --------------------------------------------------------------------

/// Missions created in [from_s, to_s], optionally with one status.
struct MissionQuery {
  double from_s{0.0};
  double to_s{0.0};
  std::optional<MissionStatus> status;
};

/// One run of a task: its assignment and, once it ended, the robot's result.
struct TaskRun {
  AssignmentRecord assignment;
  std::optional<core::TaskResult> result;  ///< duration, utilities, errors, share, dropped views
};

/// One view pose dropped in a run of a task (SqliteStore::task_dropped_views).
struct DroppedViewHit {
  std::string assignment_id;
  std::string robot_id;
  double recorded_s{0.0};  ///< when the run's result was stored, s (store clock)
  core::DroppedView view;  ///< plan index, reason, detail
};

/// One progress sample located in the mission history.
struct ViewHit {
  std::int64_t mission_id{0};
  std::int64_t task_id{0};
  core::ProgressSample sample;
};

/// One run with poses inside a spatial query, and how many of its samples matched.
struct RunHit {
  std::int64_t mission_id{0};
  std::int64_t task_id{0};
  std::string assignment_id;
  std::string robot_id;
  std::size_t samples{0};  ///< matching samples
  double first_s{0.0};     ///< first matching sample time
  double last_s{0.0};      ///< last matching sample time
};

/// Samples whose positions lie in a box, or within a radius of a point, in [from_s, to_s].
class SpatialQuery {
 public:
  /// Positions inside `box`; throws std::invalid_argument on a non-finite or inverted box
  /// or on from_s > to_s.
  [[nodiscard]] static SpatialQuery in_box(const Box& box, double from_s, double to_s);
  /// Positions within `radius` (m, > 0) of `center`; throws std::invalid_argument likewise.
  [[nodiscard]] static SpatialQuery near(const core::Vec3& center, double radius, double from_s,
                                         double to_s);

  /// Bounding box of the region, m.
  [[nodiscard]] const Box& bounds() const { return bounds_; }
  /// Radius around the box centre, m; nullopt for a box query.
  [[nodiscard]] const std::optional<double>& radius() const { return radius_; }
  [[nodiscard]] double from_s() const { return from_s_; }
  [[nodiscard]] double to_s() const { return to_s_; }

 private:
  SpatialQuery(const Box& bounds, std::optional<double> radius, double from_s, double to_s);
  Box bounds_;
  std::optional<double> radius_;
  double from_s_;
  double to_s_;
};

}  // namespace adit::storage
