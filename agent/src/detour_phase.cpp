#include "detour_phase.hpp"

namespace adit::agent::internal {
namespace {

// Distance between the waypoints of a detour (each is checked before it is commanded), m.
constexpr double kDetourSpacing = 0.5;

}  // namespace

RouteAttempt DetourPhase::plan(TaskContext& ctx, const Odometry& odom, const core::ViewPose& goal) {
  if (ctx.ground()) ctx.route.set_camera_height(goal.position.z() - ctx.sweep.feet_z);
  // Grown by the sweep's reach only, to keep narrow passages open: each waypoint is checked
  // against the sweep before it is commanded.
  return ctx.plan_route(odom.position, goal,
                        ctx.map.reach_checker({odom.position, goal.position}, kSweepReach),
                        kDetourSpacing);
}

DetourStep DetourPhase::begin(TaskContext& ctx, const Odometry& odom, const core::ViewPose& goal,
                              std::size_t tour_index) {
  planned_at_s_ = ctx.map.last_update_s();
  const RouteAttempt detour = plan(ctx, odom, goal);
  if (detour.outcome == RouteOutcome::kRetry) {
    ctx.robot.stop();  // tried again at the next map update
    return {DetourStatus::kRetry, {}};
  }
  if (detour.outcome == RouteOutcome::kNoRoute) return {DetourStatus::kNoRoute, detour.detail};
  to_ = tour_index;
  return follow(ctx, odom);
}

DetourStep DetourPhase::follow(TaskContext& ctx, const Odometry& odom) {
  Route& route = ctx.route;
  // The pieces ahead free in M_C and the next waypoint commandable; else re-plan from here
  // over the newest sweep (once per map update; else hold).
  const core::Path ahead = route.advance(odom, ctx.config.waypoint_tolerance);
  if (ctx.map.checker_for(ahead).first_blocked_segment(ahead) ||
      !ctx.commandable(route.next_waypoint())) {
    ctx.robot.stop();
    if (planned_at_s_ == ctx.map.last_update_s()) return {DetourStatus::kHeld, {}};
    ctx.map.update_now(odom, ctx.robot);
    planned_at_s_ = ctx.map.last_update_s();
    const RouteAttempt detour = plan(ctx, odom, route.destination());
    if (detour.outcome == RouteOutcome::kNoRoute) return {DetourStatus::kNoRoute, detour.detail};
    // A new route is checked like the old one from the next tick; else tried again.
    return {DetourStatus::kReplanned, {}};
  }
  const core::PoseSequence reference = route.reference();
  ctx.robot.command_velocity(
      ctx.controller.solve(odom, reference, ctx.config.inspection_speed, ctx.sweep_obstacles()));
  ctx.trace.reference = reference.size() > 1 ? reference[1] : reference.front();
  return {DetourStatus::kFollowing, {}};
}

}  // namespace adit::agent::internal
