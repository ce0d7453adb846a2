#pragma once

#include "adit/agent/agent_config.hpp"
#include "adit/agent/robot_backend.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "current_map.hpp"

#include <cstddef>
#include <limits>
#include <string>

namespace adit::agent::internal {

/// What a route request came to.
enum class RouteOutcome {
  kPlanned,  ///< a route is ready (the Route now drives it)
  kRetry,    ///< not now (the planner's budget ran out, or the start is too tight to plan
             ///< from): another try is due at the next map update
  kNoRoute,  ///< proven by the planner, the goal is invalid, or `route_tries` tries failed
};

/// A route request's outcome and why (empty when planned).
struct RouteAttempt {
  RouteOutcome outcome{RouteOutcome::kNoRoute};
  std::string detail;
};

/// The route the robot drives (to the task, around an obstacle, home) and the tries of the
/// request that made it: OMPL over M_C, cut into pieces, the camera poses along it and the
/// waypoint the robot makes for next.
///
/// One request is one goal: its failed tries are counted, each with twice the previous
/// iteration budget (seeded, bounded by work), until one succeeds or `route_tries` fail. A
/// failed try leaves the route that was driven as it was. Not thread-safe.
class Route {
 public:
  /// Plans from `from` (camera) to `goal` over `checker` (M_C, maybe grown), waypoints at
  /// most `spacing` m apart; `map` answers where the goal's body stands and the map update
  /// of this try. `goal` by value: callers pass the current route's end, which this replaces.
  [[nodiscard]] RouteAttempt plan(const core::Vec3& from, core::ViewPose goal,
                                  const mapping::CollisionChecker& checker, double spacing,
                                  CurrentMap& map, const core::PlatformLimits& limits,
                                  const AgentConfig& config);
  /// Moves past the waypoints within `tolerance` (m) of the robot; the route from the last
  /// one passed through the next two (the pieces to check before they are driven).
  [[nodiscard]] core::Path advance(const Odometry& odom, double tolerance);
  /// The poses still to drive, from the last waypoint passed to the goal.
  [[nodiscard]] core::PoseSequence reference() const;
  /// True at the last waypoint, within `tolerance` (m) of the goal.
  [[nodiscard]] bool arrived(const Odometry& odom, double tolerance) const;

  [[nodiscard]] bool empty() const { return path_.empty(); }
  /// The goal of the last request (the route's end once planned).
  [[nodiscard]] const core::ViewPose& goal() const { return goal_; }
  /// The route's last pose: the goal it was planned to (the route must not be empty).
  [[nodiscard]] const core::ViewPose& destination() const { return poses_.back(); }
  /// The last waypoint passed (the route must not be empty).
  [[nodiscard]] const core::ViewPose& last_passed() const { return poses_[next_ - 1]; }
  /// The waypoint the robot makes for (the route must not be empty).
  [[nodiscard]] const core::ViewPose& next_waypoint() const {
    return poses_[std::min(next_, path_.size() - 1)];
  }
  /// True when the last try was at this map update (the next is due at the next one).
  [[nodiscard]] bool tried_at(double map_update_s) const { return tried_at_s_ == map_update_s; }
  /// True when the last try found the robot's own place too tight to plan from.
  [[nodiscard]] bool start_tight() const { return start_tight_; }
  /// Ground: the camera above the floor along the route, m.
  void set_camera_height(double h) { camera_height_ = h; }

 private:
  core::Path path_;            // body points (ground: floor points), cut into pieces
  core::PoseSequence poses_;   // camera poses along `path_`, ending at the goal pose
  std::size_t next_{1};        // index of the waypoint the robot makes for
  double camera_height_{0.0};  // ground: camera above the floor point, m
  core::ViewPose goal_;
  int failures_{0};
  double tried_at_s_{-std::numeric_limits<double>::infinity()};
  bool start_tight_{false};
};

}  // namespace adit::agent::internal
