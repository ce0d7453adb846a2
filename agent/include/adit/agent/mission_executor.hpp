#pragma once

#include "adit/agent/agent_config.hpp"
#include "adit/agent/robot_backend.hpp"
#include "adit/agent/tracking_controller.hpp"
#include "adit/core/mission.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace adit::core {
class InspectionQuality;
}  // namespace adit::core

namespace adit::mapping {
class CollisionChecker;
}  // namespace adit::mapping

namespace adit::agent {

namespace internal {
struct Task;
}

/// What one input or tick produced for the server (the Agent sends it over the Bus).
struct ExecutorOutput {
  std::vector<core::CommandAck> acks;          ///< answers to assignments and commands
  std::vector<core::ProgressSample> progress;  ///< seq increasing by one, no gaps
  std::optional<core::TaskResult> result;      ///< how the current assignment ended
  std::optional<core::MapBlob> observed_map;   ///< M_C at the end of an assignment

  /// Appends `other` (keeps the order).
  void append(ExecutorOutput other);
};

/// How a view pose fared in UpdatePlan (kept for the result's reason and for tests).
struct PoseRepairNote {
  std::size_t index{0};  ///< index in the assignment's view plan
  bool dropped{false};   ///< false: moved
  double moved_m{0.0};
  std::string reason;
  core::DropReason cause{core::DropReason::kInCollision};  ///< why (UpdatePlan: in collision)
};

/// What the executor did in its last tick (for logs, tests and the benchmark).
struct TickTrace {
  double stamp_s{0.0};
  core::TaskPhase phase{core::TaskPhase::kIdle};
  core::TrackingMode mode{core::TrackingMode::kGlobal};
  std::optional<core::ViewPose> reference;  ///< first pose given to the tracker
  double planning_s{0.0};                   ///< wall time of the tick's planning + control, s
};

/// Algorithm 1 of the paper (METHOD.md §3-§6) for one robot, one assignment at a time.
///
/// On an accepted assignment: NavigateToTask (OMPL path over the historical map M_H, cut into
/// segments of `segment_length`; before and while each is driven it is checked against the
/// current map M_C, which starts as a copy of M_H and integrates LiDAR scans at
/// `map_update_hz`; a blocked piece is re-planned over M_C. Planning is bounded by
/// iterations (`planner_iterations`, seeded): when a try's budget runs out the robot stops and
/// tries again at each map update with twice the budget (backing off toward the last waypoint
/// passed when its own position is too tight to plan from); a kUnreachable result comes only
/// when the planner proves there is no route over the current map or after `route_tries`
/// tries, and its reason says which), then isCollisionFree/UpdatePlan over M_C
/// for the body grown by the reach it keeps from the LiDAR sweep (poses moved or dropped, with
/// reasons), ComputeVisitingTour (SA-TSP from the robot's position), and the adaptive loop:
/// each tick the core decision over the newest LiDAR sweep, the tracker on the chosen path
/// (never on a pose that is in collision in M_C or within the body's reach of the sweep),
/// viewpoint utility from the newest depth image, a progress sample, and CheckThreshold
/// (complete when every tour pose is visited or dropped). When the next tour pose is
/// commandable but the straight line to it is blocked in M_C (a new object in between), a
/// local OMPL route around over M_C (waypoints every 0.5 m, each checked like any commanded
/// pose, re-planned when blocked) is tracked until the pose is visited; no such route drops
/// it ("no collision-free route in the current map"). The next tour pose (with those within
/// `visit_tolerance` of it) is also dropped with its reason (in `repairs()` and the result)
/// when, since the last pose was visited or dropped, the robot has held `hold_timeout_s` in
/// all (the pose and its repairs in collision in M_C, or within the body's reach of the sweep)
/// or none was visited or dropped in `stall_timeout_s`; the tour goes on over the rest. The
/// result carries its reason and summary measures; M_C goes back as the observed map. In
/// kBaseline mode the global tour is tracked directly.
///
/// Time is the robot's clock: the caller calls `tick()` once per period (1 / tick_hz) and
/// advances the backend in between (`RobotBackend::wait_until`). Not thread-safe: one
/// thread (the Agent's loop) calls every member.
class MissionExecutor {
 public:
  /// `robot` must outlive the executor. Throws std::invalid_argument on an invalid config.
  MissionExecutor(RobotBackend& robot, AgentConfig config);
  ~MissionExecutor();
  MissionExecutor(const MissionExecutor&) = delete;
  MissionExecutor& operator=(const MissionExecutor&) = delete;

  /// Keeps a map version (M_H) for later assignments. Throws std::invalid_argument when the
  /// blob is malformed (bad checksum, format or bytes).
  void add_map(const core::MapBlob& map);
  /// True when `add_map` got that map id and version.
  [[nodiscard]] bool has_map(const std::string& map_id, std::uint64_t version) const;

  /// Handles an assignment for any robot: ignored (empty output) when it is for another
  /// robot, older than the newest epoch seen, or a repeat of the current one; a revoke of the
  /// current assignment stops it (kAborted); an invalid one (empty plan, non-finite pose or
  /// parameter, unknown map version) is refused (ack + kRefused result with the reason); a
  /// valid one replaces any current task (kAborted "superseded") and starts.
  [[nodiscard]] ExecutorOutput handle(const core::Assignment& assignment);
  /// Pause / resume / abort / return home; always acknowledged (kStaleEpoch for an epoch
  /// older than the current assignment's, kInvalidArgument when it does not apply now).
  [[nodiscard]] ExecutorOutput handle(const core::Command& command);
  /// While true the robot holds still (phase kPaused reported); used for the kHold policy.
  void set_hold(bool hold);

  /// One planning + control period at the robot's current time.
  [[nodiscard]] ExecutorOutput tick();

  [[nodiscard]] core::TaskPhase phase() const;
  /// The current (or last) assignment, if any.
  [[nodiscard]] const std::optional<core::Assignment>& assignment() const { return assignment_; }
  /// True while an assignment is being worked on (navigating, inspecting or paused).
  [[nodiscard]] bool busy() const;
  /// The robot's state for the heartbeat.
  [[nodiscard]] core::RobotState state() const;
  /// The last tick's trace.
  [[nodiscard]] const TickTrace& trace() const { return trace_; }
  /// UpdatePlan's notes for the current (or last) assignment.
  [[nodiscard]] const std::vector<PoseRepairNote>& repairs() const;
  /// Route re-plans done in NavigateToTask for the current (or last) assignment.
  [[nodiscard]] int replans() const;
  /// The visiting tour Z* of the current (or last) assignment (empty before inspection).
  [[nodiscard]] const core::PoseSequence& tour() const;
  /// Coverage at spec of the current (or last) task's ROI, fed on its view-taking ticks;
  /// nullptr before its inspection began.
  [[nodiscard]] const core::InspectionQuality* inspection_quality() const;
  /// Visited flags of the tour poses.
  [[nodiscard]] std::vector<bool> visited() const;
  [[nodiscard]] const AgentConfig& config() const { return config_; }

 private:
  [[nodiscard]] ExecutorOutput start(const core::Assignment& assignment);
  [[nodiscard]] ExecutorOutput finish(core::ResultStatus status, std::string reason);
  [[nodiscard]] ExecutorOutput refuse(const core::Assignment& assignment, core::ErrorCode code,
                                      std::string reason) const;
  [[nodiscard]] std::optional<std::pair<core::ErrorCode, std::string>> validate(
      const core::Assignment& assignment) const;
  // The body point the map checks for a camera position (ground: the floor under it).
  [[nodiscard]] std::optional<core::Vec3> body_point(const core::Vec3& camera);
  // The checker over the whole of M_C as it is now (rebuilt when a scan changed M_C).
  [[nodiscard]] const mapping::CollisionChecker& whole_checker();
  // The local checker when it answers exactly at every point, else whole_checker().
  [[nodiscard]] const mapping::CollisionChecker& checker_for(const core::Path& points);
  // What a route request came to: a route (in the task's route), another try due at the next
  // map update (the planner's budget ran out, or the start is too tight to plan from), or no
  // route (proven by the planner, or config_.route_tries tries failed; `reason` says which).
  enum class RouteOutcome { kPlanned, kRetry, kNoRoute };
  struct RouteAttempt {
    RouteOutcome outcome{RouteOutcome::kNoRoute};
    std::string reason;  // empty when planned
  };
  // Plans the route from `from` (camera) to `goal` over M_C (the whole-map checker, waypoints
  // segment_length apart). `goal` by value: callers pass the current route's end, which this
  // replaces.
  [[nodiscard]] RouteAttempt plan_route(const core::Vec3& from, core::ViewPose goal);
  // The same over `checker`, with waypoints at most `spacing` metres apart. Tries of one goal
  // are counted (each with twice the previous iteration budget) until one succeeds.
  [[nodiscard]] RouteAttempt plan_route(const core::Vec3& from, core::ViewPose goal,
                                        const mapping::CollisionChecker& checker, double spacing);
  // NavigateToTask with a pending route: one try per map update (else hold, backing off toward
  // the last waypoint passed when the start was too tight); true when a route is ready.
  [[nodiscard]] bool retry_route(ExecutorOutput& out, const Odometry& odom);
  // A checker over M_C around `points` (m) for the body's radius grown by `extra` (m).
  [[nodiscard]] mapping::CollisionChecker reach_checker(const core::Path& points,
                                                        double extra) const;
  // Valid in M_C, and no point of the newest sweep within the body's reach of it (at the
  // camera and, ground, half-way down to the feet: M_C lags the sweep).
  [[nodiscard]] bool commandable(const core::ViewPose& pose);
  // The tracker's clearance query over the newest sweep.
  [[nodiscard]] ObstacleQuery sweep_obstacles() const;
  // Inspection: a route around what blocks the straight line to tour pose `goal`, over M_C
  // for the reach checker's body.
  [[nodiscard]] RouteAttempt plan_detour(const Odometry& odom, core::ViewPose goal);
  // Tracks the detour (re-planned when blocked), the same rules as every commanded pose.
  void follow_detour(ExecutorOutput& out, const Odometry& odom);
  // Moves past the route waypoints within waypoint_tolerance; the route from the last one
  // passed through the next two.
  core::Path advance_route(const Odometry& odom);
  void navigate(ExecutorOutput& out, const Odometry& odom);
  void inspect(ExecutorOutput& out, const Odometry& odom);
  void update_current_map(const Odometry& odom);
  void begin_inspection(ExecutorOutput& out, const Odometry& odom);
  // UpdatePlan over M_C for these view-plan poses, then ComputeVisitingTour from the robot
  // and a new adaptive planner; false when the task ended (nothing left to visit).
  [[nodiscard]] bool plan_views(ExecutorOutput& out, const Odometry& odom,
                                const std::vector<std::size_t>& plan_indices);
  // "v of p view poses visited, d dropped: #i why; ..." for the result, empty when none was.
  [[nodiscard]] std::string drop_reason() const;
  // Drops the next tour pose (and those within visit_tolerance of it) with `cause` and
  // `reason`, and plans the tour over the rest (or finishes).
  void drop_next(ExecutorOutput& out, const Odometry& odom, core::DropReason cause,
                 std::string reason);
  void emit_progress(ExecutorOutput& out, const Odometry& odom);

  RobotBackend& robot_;
  AgentConfig config_;
  TrackingController controller_;
  std::map<std::pair<std::string, std::uint64_t>, core::MapBlob> maps_;
  std::optional<core::Assignment> assignment_;
  std::uint64_t highest_epoch_{0};
  std::unique_ptr<internal::Task> task_;
  core::ViewPose home_;
  bool hold_{false};
  TickTrace trace_;
};

}  // namespace adit::agent
