#include "task_context.hpp"

#include "adit/mapping/pose_repair.hpp"

#include <sstream>

namespace adit::agent::internal {

std::string one_decimal(double v) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << v;
  return out.str();
}

std::string format_point(const core::Vec3& p) {
  std::ostringstream s;
  s.precision(3);
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

bool Sweep::refresh(const RobotBackend& robot) {
  if (const auto scan = robot.latest_scan(); scan && scan->sequence != sequence) {
    cloud = std::make_unique<core::KdTreeCloud>(scan->points);
    sequence = scan->sequence;
  }
  return cloud != nullptr;
}

TaskContext::TaskContext(RobotBackend& backend, const AgentConfig& agent_config,
                         TrackingController& tracker, TickTrace& tick_trace,
                         mapping::OccupancyMap prior)
    : robot(backend),
      config(agent_config),
      controller(tracker),
      trace(tick_trace),
      map(std::move(prior), backend.limits(), agent_config) {}

RouteAttempt TaskContext::plan_route(const core::Vec3& from, const core::ViewPose& goal) {
  return plan_route(from, goal, map.whole_checker(), config.segment_length);
}

RouteAttempt TaskContext::plan_route(const core::Vec3& from, const core::ViewPose& goal,
                                     const mapping::CollisionChecker& checker, double spacing) {
  RouteAttempt attempt = route.plan(from, goal, checker, spacing, map, robot.limits(), config);
  if (attempt.outcome == RouteOutcome::kPlanned) controller.reset();
  return attempt;
}

bool TaskContext::commandable(const core::ViewPose& p) {
  if (!mapping::pose_valid(p, map.checker_for({p.position}))) return false;
  core::PointFilter body;
  body.max_range = robot.limits().radius + kSweepReach;
  if (!ground()) return !sweep.cloud->nearest(p.position, body);
  body.min_z = sweep.feet_z + 0.2;
  const core::Vec3 mid(p.position.x(), p.position.y(), 0.5 * (p.position.z() + sweep.feet_z));
  return !sweep.cloud->nearest(p.position, body) && !sweep.cloud->nearest(mid, body);
}

ObstacleQuery TaskContext::sweep_obstacles() const {
  core::PointFilter filter;
  filter.max_range = robot.limits().radius + config.tracking.clearance + 0.3;
  if (ground()) filter.min_z = sweep.feet_z + 0.25;
  const core::KdTreeCloud* cloud = sweep.cloud.get();
  return [cloud, filter](const core::Vec3& p) -> std::optional<core::Vec3> {
    const auto n = cloud->nearest(p, filter);
    if (!n) return std::nullopt;
    return n->point;
  };
}

}  // namespace adit::agent::internal
