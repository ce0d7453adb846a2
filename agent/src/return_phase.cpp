#include "return_phase.hpp"

namespace adit::agent::internal {

ReturnStep ReturnPhase::to_return(const RouteStep& step) {
  switch (step.status) {
    case RouteStatus::kDriving: return {ReturnStatus::kDriving, step.detail};
    case RouteStatus::kWaiting: return {ReturnStatus::kWaiting, step.detail};
    case RouteStatus::kArrived: return {ReturnStatus::kHome, step.detail};
    case RouteStatus::kNoRoute: break;
  }
  return {ReturnStatus::kNoWay, step.detail};
}

ReturnStep ReturnPhase::start(TaskContext& ctx, const Odometry& odom) {
  return to_return(route_.start(ctx, odom, home_));
}

ReturnStep ReturnPhase::step(TaskContext& ctx, const Odometry& odom) {
  const ReturnStep step = to_return(route_.step(ctx, odom));
  if (step.status == ReturnStatus::kHome) ctx.robot.stop();
  return step;
}

}  // namespace adit::agent::internal
