#pragma once

#include "task_context.hpp"

#include <cstddef>
#include <optional>
#include <string>

namespace adit::agent::internal {

/// Where a detour stands after a tick.
enum class DetourStatus {
  kFollowing,  ///< a waypoint of the route around went to the tracker
  kRetry,      ///< no route around now (the planner's budget, a tight start): the robot
               ///< holds; tried again at the next map update
  kReplanned,  ///< the route ahead was blocked and was re-planned from here over the newest
               ///< sweep: the robot holds this tick
  kHeld,       ///< the route ahead is blocked and was already re-planned at this map update:
               ///< the robot holds (the inspection times the hold)
  kNoRoute,    ///< no collision-free route around (`detail` says why): drop the pose
};

/// A detour's status and why (empty unless kNoRoute).
struct DetourStep {
  DetourStatus status{DetourStatus::kFollowing};
  std::string detail;
};

/// Detour: when the next tour pose is commandable but the straight line to it is blocked in
/// M_C (a new object in between), a local OMPL route around over M_C for the body grown by the
/// sweep's reach (waypoints every 0.5 m), tracked at inspection speed until the pose is
/// visited; each waypoint is checked like any commanded pose, and the route is re-planned when
/// blocked, once per map update. Not thread-safe.
class DetourPhase {
 public:
  /// The tour index the detour leads to, if one is being followed.
  [[nodiscard]] std::optional<std::size_t> target() const { return to_; }
  /// Ends the detour (its pose visited, not commandable, or a new tour).
  void end() { to_.reset(); }
  /// True when no detour was planned at the current map update (one may be now).
  [[nodiscard]] bool due(const CurrentMap& map) const {
    return planned_at_s_ != map.last_update_s();
  }
  /// Plans a route around to tour pose `tour_index` at `goal` and, when planned, follows it
  /// from this tick.
  [[nodiscard]] DetourStep begin(TaskContext& ctx, const Odometry& odom, const core::ViewPose& goal,
                                 std::size_t tour_index);
  /// One tick along the route around (re-planned when blocked).
  [[nodiscard]] DetourStep follow(TaskContext& ctx, const Odometry& odom);

 private:
  [[nodiscard]] static RouteAttempt plan(TaskContext& ctx, const Odometry& odom,
                                         const core::ViewPose& goal);

  std::optional<std::size_t> to_;  // tour index of the pose the detour leads to
  double planned_at_s_{-1.0};      // map update of the last plan
};

}  // namespace adit::agent::internal
