#include "route_phase.hpp"

namespace adit::agent::internal {

RouteStep RoutePhase::start(TaskContext& ctx, const Odometry& odom, const core::ViewPose& goal) {
  const RouteAttempt route = ctx.plan_route(odom.position, goal);
  if (route.outcome == RouteOutcome::kNoRoute) return {RouteStatus::kNoRoute, route.detail};
  pending_ = route.outcome == RouteOutcome::kRetry;  // tried again at the next map update
  blocked_near_.reset();
  return {pending_ ? RouteStatus::kWaiting : RouteStatus::kDriving, route.detail};
}

RouteStep RoutePhase::retry(TaskContext& ctx, const Odometry& odom) {
  Route& route = ctx.route;
  if (route.tried_at(ctx.map.last_update_s())) {
    // Hold until the next map update; from a tight spot, back off along the route driven.
    if (route.start_tight() && !route.empty()) {
      const core::PoseSequence back{route.last_passed()};
      ctx.robot.command_velocity(
          ctx.controller.solve(odom, back, 0.5 * ctx.config.navigation_speed, nullptr));
    } else {
      ctx.robot.stop();
    }
    return {RouteStatus::kWaiting, {}};
  }
  const core::Vec3 from = ctx.map.body_point(odom.position) || route.empty()
                              ? odom.position
                              : route.last_passed().position;
  const RouteAttempt attempt = ctx.plan_route(from, route.goal());
  if (attempt.outcome == RouteOutcome::kPlanned) {
    pending_ = false;
    return {RouteStatus::kDriving, {}};
  }
  ctx.robot.stop();
  if (attempt.outcome == RouteOutcome::kRetry) return {RouteStatus::kWaiting, attempt.detail};
  return {RouteStatus::kNoRoute,
          (blocked_near_ ? "route blocked near " + format_point(*blocked_near_) + " and "
                         : std::string()) +
              "no route over the current map: " + attempt.detail};
}

RouteStep RoutePhase::step(TaskContext& ctx, const Odometry& odom) {
  Route& route = ctx.route;
  // The piece being driven and the next one must be free in M_C; else re-plan over M_C.
  if (!pending_) {
    const core::Path ahead = route.advance(odom, ctx.config.waypoint_tolerance);
    if (const auto blocked = ctx.map.checker_for(ahead).first_blocked_segment(ahead)) {
      ++replans_;
      pending_ = true;
      blocked_near_ = ahead[std::min(*blocked + 1, ahead.size() - 1)];
    }
  }
  if (pending_) {
    RouteStep tried = retry(ctx, odom);
    if (tried.status != RouteStatus::kDriving) return tried;
  }
  if (route.arrived(odom, ctx.config.waypoint_tolerance)) return {RouteStatus::kArrived, {}};
  const core::PoseSequence reference = route.reference();
  ctx.robot.command_velocity(
      ctx.controller.solve(odom, reference, ctx.config.navigation_speed, nullptr));
  ctx.trace.reference = reference.size() > 1 ? reference[1] : reference.front();
  return {RouteStatus::kDriving, {}};
}

}  // namespace adit::agent::internal
