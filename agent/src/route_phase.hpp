#pragma once

#include "task_context.hpp"

#include <optional>
#include <string>

namespace adit::agent::internal {

/// Where NavigateToTask (or the way home) stands after a tick.
enum class RouteStatus {
  kDriving,  ///< the route is driven (a reference went to the tracker)
  kWaiting,  ///< no route yet: the robot holds (or backs off from a tight spot) until the
             ///< next try at the next map update
  kArrived,  ///< at the route's goal
  kNoRoute,  ///< no route to the goal (`detail` says why): the phase is over
};

/// A route phase's status and why: the reason for kNoRoute, the planner's for a kWaiting
/// that just tried (empty otherwise).
struct RouteStep {
  RouteStatus status{RouteStatus::kWaiting};
  std::string detail;
};

/// NavigateToTask: drives the context's route to a goal over M_C. Before and while each piece
/// is driven, it and the next one are checked against M_C; a blocked piece is re-planned from
/// the robot (counted in `replans()`). A try that is not proven (the budget ran out, a tight
/// start) is repeated at each map update, backing off toward the last waypoint passed when the
/// start was too tight; kNoRoute comes when the planner proves there is none or the tries run
/// out. Not thread-safe.
class RoutePhase {
 public:
  /// The first try toward `goal` from the robot: kDriving (planned), kWaiting (tried again at
  /// the next map update) or kNoRoute (`detail`: the planner's reason).
  [[nodiscard]] RouteStep start(TaskContext& ctx, const Odometry& odom, const core::ViewPose& goal);
  /// One tick: check the pieces ahead, re-plan when blocked or pending, drive.
  [[nodiscard]] RouteStep step(TaskContext& ctx, const Odometry& odom);
  /// Re-plans since the phase began (a piece ahead found blocked in M_C).
  [[nodiscard]] int replans() const { return replans_; }

 private:
  // The pending request's try at this tick (or the hold until the next map update).
  [[nodiscard]] RouteStep retry(TaskContext& ctx, const Odometry& odom);

  bool pending_{false};  // a request not yet planned
  int replans_{0};
  std::optional<core::Vec3> blocked_near_;  // where the route was blocked, for the reason
};

}  // namespace adit::agent::internal
