#pragma once

#include "route_phase.hpp"

#include <string>

namespace adit::agent::internal {

/// Where the way home stands after a tick.
enum class ReturnStatus {
  kDriving,  ///< on the route home
  kWaiting,  ///< no route yet: tried again at the next map update
  kHome,     ///< at home: the robot stopped
  kNoWay,    ///< no route home (`detail` says why)
};

/// A return's status and why: as RouteStep (the reason for kNoWay, the planner's for a
/// kWaiting that just tried).
struct ReturnStep {
  ReturnStatus status{ReturnStatus::kWaiting};
  std::string detail;
};

/// Return home: NavigateToTask's route rules (RoutePhase) toward the robot's start pose over
/// M_C, after the assignment ended. Not thread-safe.
class ReturnPhase {
 public:
  explicit ReturnPhase(const core::ViewPose& home) : home_(home) {}

  /// The first try from the robot (again on a repeated command): kDriving, kWaiting or kNoWay.
  [[nodiscard]] ReturnStep start(TaskContext& ctx, const Odometry& odom);
  /// One tick on the way home; stops the robot at home.
  [[nodiscard]] ReturnStep step(TaskContext& ctx, const Odometry& odom);
  /// Re-plans on the way home.
  [[nodiscard]] int replans() const { return route_.replans(); }

 private:
  [[nodiscard]] static ReturnStep to_return(const RouteStep& step);

  core::ViewPose home_;
  RoutePhase route_;
};

}  // namespace adit::agent::internal
