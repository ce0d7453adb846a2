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

namespace adit::agent {

namespace internal {
struct Task;
enum class InspectionStatus;
}  // namespace internal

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

/// What a tick's work was (for logs, tests and the benchmark; not sent to the server).
enum class TickActivity {
  kIdle,    ///< no task, done, paused or held: the robot stopped
  kRoute,   ///< NavigateToTask: driving (or waiting for) the route to the task
  kView,    ///< inspection: the adaptive loop over the tour
  kDetour,  ///< inspection: planning or following a route around to a tour pose
  kReturn,  ///< driving (or waiting for) the route home
};

/// What the executor did in its last tick (for logs, tests and the benchmark).
struct TickTrace {
  double stamp_s{0.0};
  core::TaskPhase phase{core::TaskPhase::kIdle};
  TickActivity activity{TickActivity::kIdle};  ///< what the tick worked on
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
/// Each phase is its own unit in agent/src (route_phase, inspection_phase, detour_phase,
/// return_phase) over a shared TaskContext; this class routes inputs and ticks to them and
/// reports (acks, progress, result).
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
  /// Route re-plans done in NavigateToTask (and on the way home) for the current (or last)
  /// assignment.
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
  // One tick of the phase the task is in (route to the task, inspection, or the way home).
  void navigate(ExecutorOutput& out, const Odometry& odom);
  void return_home(const Odometry& odom);
  void inspect(ExecutorOutput& out, const Odometry& odom);
  void begin_inspection(ExecutorOutput& out, const Odometry& odom);
  // Finishes the task when the inspection's status ends it; true when it did.
  bool conclude(ExecutorOutput& out, internal::InspectionStatus status);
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
