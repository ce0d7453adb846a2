#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

// Domain records exchanged between server and agents and kept in storage. They are plain
// values in core types; the wire layer converts them to and from IDL, storage to rows.

namespace adit::core {

/// Which plan the robot tracks this tick (METHOD.md §5.5).
enum class TrackingMode { kGlobal, kAdaptive };

/// Where a robot is in its task.
enum class TaskPhase { kIdle, kNavigating, kInspecting, kReturning, kPaused, kDone };

/// How a task ended.
enum class ResultStatus { kCompleted, kUnreachable, kAborted, kFailed, kRefused };

/// Operator / server control of an agent.
enum class CommandKind { kPause, kResume, kAbort, kReturnHome };

/// Reply codes on the wire (command acknowledgements, refusals).
enum class ErrorCode { kOk, kInvalidArgument, kStaleEpoch, kUnknownMap, kBusy, kInternal };

/// Why the agent dropped a view pose of the plan.
enum class DropReason {
  kInCollision,  ///< UpdatePlan: in collision in the current map, no free pose nearby
  kUnreachable,  ///< held with no clear pose toward it (not reachable safely)
  kNoProgress,   ///< no pose visited or dropped for the stall timeout
  kOther,        ///< any other cause (the detail says which)
};

[[nodiscard]] std::string_view to_string(TrackingMode v);
[[nodiscard]] std::string_view to_string(TaskPhase v);
[[nodiscard]] std::string_view to_string(ResultStatus v);
[[nodiscard]] std::string_view to_string(CommandKind v);
[[nodiscard]] std::string_view to_string(ErrorCode v);
[[nodiscard]] std::string_view to_string(DropReason v);

/// Largest epoch, sequence number or command id a record may carry: what a signed 64-bit
/// integer holds (SQLite's INTEGER, where storage keeps them).
inline constexpr std::uint64_t kMaxCounter = 0x7fff'ffff'ffff'ffffULL;

/// Largest rise of an assignment's epoch over the highest one a robot has accepted. The
/// server raises an epoch by one each time it re-issues a task or takes it away, so a larger
/// jump is no real server's; accepted, it would fence out every real assignment after it.
inline constexpr std::uint64_t kMaxEpochJump = 1ULL << 20;

// Each record's validate() throws std::invalid_argument naming the first bad field and what
// is accepted. The wire calls it on every record it receives (a failing one is rejected,
// never handed to a handler) and before publishing. String and sequence bounds are the
// wire's (idl/wire/src/wire_limits.hpp), not part of these rules.

/// What a robot announces about itself (agent -> server, latched).
struct RobotInfo {
  std::string robot_id;
  PlatformLimits limits;
  std::string sensors;           ///< free text, e.g. "lidar:32x512 depth:80x50"
  std::string software_version;  ///< adit-agent version

  /// robot_id non-empty; limits valid (PlatformLimits::validate).
  void validate() const;
};

/// A robot's periodic state (agent -> server, ~5-10 Hz).
struct RobotState {
  std::string robot_id;
  double stamp_s{0.0};  ///< robot clock, seconds
  ViewPose pose;
  TaskPhase phase{TaskPhase::kIdle};
  TrackingMode mode{TrackingMode::kGlobal};
  double battery{1.0};  ///< state of charge, [0, 1]
  std::string assignment_id;
  std::uint64_t epoch{0};

  /// robot_id non-empty; stamp_s finite and >= 0; pose finite; battery in [0, 1]; epoch at
  /// most kMaxCounter.
  void validate() const;
};

/// A task given to one robot (server -> agent, latched per robot).
///
/// `epoch` is a fencing token: the server raises it whenever it takes the task away or
/// re-issues it, and both sides ignore anything that carries an older epoch.
struct Assignment {
  std::string robot_id;
  std::string assignment_id;
  std::uint64_t epoch{0};
  std::int64_t task_id{0};
  std::string task_name;
  std::string map_id;
  std::uint64_t map_version{0};
  std::vector<Vec3> roi;  ///< ROI polygon vertices (validated by core::Polygon when used)
  CameraModel camera;
  PoseSequence view_plan;           ///< global view plan Z of the ROI
  double deviation_threshold{0.5};  ///< Gamma_t
  int horizon{8};                   ///< N
  bool revoked{false};              ///< true: stop working on this assignment

  /// robot_id and assignment_id non-empty; epoch at most kMaxCounter. The view plan, ROI,
  /// threshold, horizon and map are not checked here: the agent refuses an assignment it
  /// cannot run with a reason the server sees (MissionExecutor::validate).
  void validate() const;
};

/// One progress sample (agent -> server, per tick or decimated); METHOD.md §6 measures.
struct ProgressSample {
  std::string robot_id;
  std::string assignment_id;
  std::uint64_t epoch{0};
  std::uint64_t seq{0};  ///< per assignment, from 0, no gaps
  double stamp_s{0.0};
  TaskPhase phase{TaskPhase::kIdle};
  ViewPose pose;
  TrackingMode mode{TrackingMode::kGlobal};
  double gamma_s{0.0};                 ///< deviation score, [0, 1)
  double viewing_distance{0.0};        ///< m; NaN when no surface is in view
  double viewing_distance_error{0.0};  ///< |r - d_view|, m; NaN when no surface is in view
  double utility{0.0};                 ///< viewpoint utility, [0, 1]; NaN when no valid pixel
  double rmse_before{0.0};             ///< RMSE Pi_GVP vs Pi_LVP before alignment, m
  double rmse_after{0.0};              ///< after alignment, m
  std::uint32_t views_visited{0};
  std::uint32_t views_planned{0};
  double path_length{0.0};         ///< travelled so far in this assignment, m
  std::uint32_t views_dropped{0};  ///< view poses dropped so far (not visited, given up)
  /// True on a tick that takes a view (inspecting, not on a detour): only these count in the
  /// measures; route, detour and return ticks are false.
  bool taking_view{false};
  double coverage{0.0};  ///< coverage at spec so far (agent's estimate), [0, 1]; NaN unknown
  double gsd_mm{0.0};    ///< ground sampling distance of the latest view, mm; NaN when none

  /// robot_id and assignment_id non-empty; epoch and seq at most kMaxCounter; stamp_s finite
  /// and >= 0; pose finite; gamma_s in [0, 1); viewing_distance and its error >= 0 or NaN;
  /// utility and coverage in [0, 1] or NaN; gsd_mm >= 0 or NaN; rmse_before, rmse_after and
  /// path_length finite and >= 0.
  void validate() const;
};

/// One view pose the agent gave up on (in TaskResult::dropped).
struct DroppedView {
  std::uint32_t plan_index{0};  ///< index in the assignment's view plan
  DropReason reason{DropReason::kOther};
  std::string detail;  ///< human-readable, e.g. "in collision and no free position within 1 m"
};

/// How an assignment ended (agent -> server, latched).
struct TaskResult {
  std::string robot_id;
  std::string assignment_id;
  std::uint64_t epoch{0};
  std::int64_t task_id{0};
  ResultStatus status{ResultStatus::kFailed};
  std::string reason;  ///< human-readable; empty on success
  double duration_s{0.0};
  double path_length{0.0};
  std::uint32_t views_visited{0};
  std::uint32_t views_planned{0};
  double mean_utility{0.0};
  double min_utility{0.0};
  double rms_distance_error{0.0};    ///< over the view-taking ticks, m
  double adaptive_share{0.0};        ///< share of ticks in adaptive mode, [0, 1]
  std::uint32_t views_dropped{0};    ///< view poses dropped (== dropped.size())
  std::vector<DroppedView> dropped;  ///< each dropped view pose, in the order dropped
  /// Coverage at spec of the ROI (agent's estimate, core::InspectionQuality), [0, 1]; NaN when
  /// not measured (no view taken).
  double coverage_at_spec{0.0};
  double mean_gsd_mm{0.0};  ///< mean ground sampling distance of the views, mm; NaN when none
  double max_gsd_mm{0.0};   ///< largest of them, mm; NaN when none
  /// Time from the first view-taking tick until the viewing-distance error stays below
  /// 0.25 m, s; NaN when it never does (core::split_distance_error).
  double settle_time_s{0.0};
  double steady_rms_error{0.0};  ///< RMS viewing-distance error after it, m; NaN when unsettled

  /// robot_id and assignment_id non-empty; epoch at most kMaxCounter; duration_s
  /// and path_length finite and >= 0; mean_utility, min_utility and coverage_at_spec in
  /// [0, 1] or NaN; rms_distance_error, the GSDs, settle_time_s and steady_rms_error >= 0
  /// or NaN; adaptive_share in [0, 1]; the dropped views as check_dropped_views.
  void validate() const;
};

/// A control command (server -> agent).
struct Command {
  std::string robot_id;
  std::uint64_t command_id{0};
  CommandKind kind{CommandKind::kPause};
  std::uint64_t epoch{0};

  /// robot_id non-empty; command_id and epoch at most kMaxCounter.
  void validate() const;
};

/// Acknowledgement of a command or a refusal of an assignment (agent -> server).
struct CommandAck {
  std::string robot_id;
  std::uint64_t command_id{0};  ///< 0 when it answers an assignment
  std::string assignment_id;
  ErrorCode code{ErrorCode::kOk};
  std::string message;

  /// robot_id non-empty; command_id at most kMaxCounter.
  void validate() const;
};

/// A whole serialised map version (bytes of an OctoMap `.bt`/`.ot`).
struct MapBlob {
  std::string map_id;
  std::uint64_t version{0};
  std::string format;  ///< "bt" or "ot"
  std::vector<std::uint8_t> bytes;
  std::uint64_t checksum{0};  ///< core::checksum64 of `bytes`
};

/// Throws std::invalid_argument naming the field when `r.views_dropped` differs from the
/// entries of `r.dropped`, or an entry's reason is not a DropReason or its plan index is not
/// below `r.views_planned`.
void check_dropped_views(const TaskResult& r);

/// The parts of the id of a map a robot sends back at the end of an assignment.
struct ObservedMapId {
  std::string map_id;  ///< the map the assignment ran on
  std::string robot_id;
  std::string assignment_id;
};
/// "<map_id>/observed/<robot_id>/<assignment_id>": the id of the map `robot_id` observed
/// during `assignment_id` (a robot id must not contain '/').
[[nodiscard]] std::string observed_map_id(const ObservedMapId& parts);
/// The parts of an id made by observed_map_id; nullopt for any other map id.
[[nodiscard]] std::optional<ObservedMapId> parse_observed_map_id(std::string_view id);

}  // namespace adit::core
