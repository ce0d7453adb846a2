#pragma once

#include "adit/agent/agent_config.hpp"
#include "adit/agent/mission_executor.hpp"
#include "adit/agent/robot_backend.hpp"
#include "adit/agent/tracking_controller.hpp"
#include "adit/core/nearest_point.hpp"
#include "current_map.hpp"
#include "route.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace adit::agent::internal {

/// What a commanded pose keeps from the newest LiDAR sweep beyond the body's radius, m.
inline constexpr double kSweepReach = 0.1;

/// True for a ground platform (its body stands on the floor under the camera).
[[nodiscard]] inline bool is_ground(const core::PlatformLimits& limits) {
  return limits.kind == core::PlatformKind::kGround;
}
/// "3.0" for 3: seconds and metres in reasons, one decimal.
[[nodiscard]] std::string one_decimal(double v);
/// "(x, y, z)" with three significant digits, for reasons.
[[nodiscard]] std::string format_point(const core::Vec3& p);

/// The newest LiDAR sweep as a k-d tree, and the floor height under the robot (ground).
struct Sweep {
  std::unique_ptr<core::KdTreeCloud> cloud;  // null before the first sweep
  std::uint64_t sequence{0};
  double feet_z{0.0};  // ground: the floor under the robot at the last inspection tick, m

  /// Rebuilds the tree when the robot has a newer sweep; false while it has none.
  bool refresh(const RobotBackend& robot);
};

/// What the phases of one assignment share: the robot, the config, the tracker, the tick's
/// trace, the current map M_C, the route being driven (to the task, around, home: one at a
/// time) and the newest sweep. Owned by the executor's task; the references outlive it. Not
/// thread-safe: the executor's thread.
struct TaskContext {
  TaskContext(RobotBackend& robot, const AgentConfig& config, TrackingController& controller,
              TickTrace& trace, mapping::OccupancyMap prior);

  RobotBackend& robot;
  const AgentConfig& config;
  TrackingController& controller;
  TickTrace& trace;
  CurrentMap map;
  Route route;
  Sweep sweep;

  [[nodiscard]] bool ground() const { return is_ground(robot.limits()); }
  /// Plans the route from `from` (camera) to `goal` over the whole of M_C, waypoints
  /// `segment_length` apart; the tracker starts afresh on a new route.
  [[nodiscard]] RouteAttempt plan_route(const core::Vec3& from, const core::ViewPose& goal);
  /// The same over `checker`, waypoints at most `spacing` m apart.
  [[nodiscard]] RouteAttempt plan_route(const core::Vec3& from, const core::ViewPose& goal,
                                        const mapping::CollisionChecker& checker, double spacing);
  /// Valid in M_C, and no point of the newest sweep within the body's reach of it (at the
  /// camera and, ground, half-way down to the feet: M_C lags the sweep). Needs a sweep.
  [[nodiscard]] bool commandable(const core::ViewPose& pose);
  /// The tracker's clearance query over the newest sweep (valid while the sweep is).
  [[nodiscard]] ObstacleQuery sweep_obstacles() const;
};

}  // namespace adit::agent::internal
