#include "route.hpp"

#include "adit/mapping/path_planner.hpp"
#include "task_context.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace adit::agent::internal {
namespace {

// The valid body position nearest to `camera` for `checker` (ground: the floor point within
// `max_drop` below; aerial: the position itself), searched on rings one voxel apart out to
// `reach` metres: the current map may claim the robot's own place (a floor hole its LiDAR
// carved, a noisy voxel) while it stands there, and a route must start somewhere valid.
std::optional<core::Vec3> nearest_valid(const mapping::CollisionChecker& checker,
                                        const core::Vec3& camera, double max_drop, double reach) {
  const bool ground = checker.platform().kind == core::PlatformKind::kGround;
  const auto at = [&](const core::Vec3& p) -> std::optional<core::Vec3> {
    if (ground) return checker.valid_position(p, max_drop);
    return checker.is_free(p) ? std::optional<core::Vec3>(p) : std::nullopt;
  };
  if (const auto here = at(camera)) return here;
  const double step = checker.resolution();
  for (double r = step; r <= reach + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * r / step)));
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      if (const auto p = at(camera + core::Vec3(r * std::cos(a), r * std::sin(a), 0.0))) return p;
    }
  }
  return std::nullopt;
}

// Inserts points every `spacing` metres so that no piece of the route is longer.
core::Path segment_route(const core::Path& path, double spacing) {
  core::Path out{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const core::Vec3 a = path[i - 1];
    const core::Vec3 b = path[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 1; k <= pieces; ++k) out.push_back(a + (b - a) * (double(k) / pieces));
  }
  return out;
}

}  // namespace

RouteAttempt Route::plan(const core::Vec3& from, core::ViewPose goal,
                         const mapping::CollisionChecker& checker, double spacing, CurrentMap& map,
                         const core::PlatformLimits& limits, const AgentConfig& config) {
  if (goal.position != goal_.position || goal.yaw != goal_.yaw) failures_ = 0;  // a new request
  goal_ = goal;
  tried_at_s_ = map.last_update_s();
  // Not proven: another try at the next map update, until route_tries have failed.
  const auto retry = [&](std::string why) {
    ++failures_;
    if (failures_ >= config.route_tries) {
      return RouteAttempt{RouteOutcome::kNoRoute, "no route found in " + std::to_string(failures_) +
                                                      " tries (not proven unreachable): " + why};
    }
    return RouteAttempt{RouteOutcome::kRetry, std::move(why)};
  };
  const double reach = limits.radius;
  const auto start = nearest_valid(checker, from, limits.camera_z_max + map.resolution(), reach);
  const auto end = map.body_point(goal.position);
  start_tight_ = !start;
  if (!start) {
    return retry("the robot's position " + format_point(from) +
                 " is not valid in the map (nor any within " + one_decimal(reach) + " m)");
  }
  if (!end) {
    return {RouteOutcome::kNoRoute,
            "the goal " + format_point(goal.position) + " is not valid in the map"};
  }
  const int doublings = std::min(failures_, 16);
  const mapping::PathPlanner planner(
      checker,
      mapping::PlannerOptions{config.planner_iterations << doublings, config.planner_time_cap_s,
                              static_cast<std::uint32_t>(config.seed % 0xffffffffULL) + 1U});
  const mapping::PlanResult result = planner.plan(*start, *end);
  const std::string why = std::string(mapping::to_string(result.status)) + ": " + result.reason;
  switch (result.status) {
    case mapping::PlanStatus::kSuccess: break;
    case mapping::PlanStatus::kBudgetExhausted: return retry(why);
    case mapping::PlanStatus::kStartInCollision: start_tight_ = true; return retry(why);
    case mapping::PlanStatus::kGoalInCollision:
    case mapping::PlanStatus::kUnreachable: return {RouteOutcome::kNoRoute, why};
  }
  failures_ = 0;
  path_ = segment_route(result.path, spacing);
  poses_.clear();
  const core::Vec3 lift(0, 0, camera_height_);
  for (std::size_t i = 0; i < path_.size(); ++i) {
    const core::Vec3 d = path_[std::min(i + 1, path_.size() - 1)] - path_[i == 0 ? 0 : i - 1];
    poses_.push_back({path_[i] + lift, std::atan2(d.y(), d.x())});
  }
  poses_.back() = goal;
  next_ = 1;
  return {RouteOutcome::kPlanned, {}};
}

core::Path Route::advance(const Odometry& odom, double tolerance) {
  while (next_ + 1 < poses_.size() && (odom.position - poses_[next_].position).norm() < tolerance) {
    ++next_;
  }
  core::Path ahead{path_[next_ - 1]};
  for (std::size_t i = next_; i < std::min(path_.size(), next_ + 2); ++i) ahead.push_back(path_[i]);
  return ahead;
}

core::PoseSequence Route::reference() const {
  return core::PoseSequence(poses_.begin() + static_cast<std::ptrdiff_t>(next_ - 1), poses_.end());
}

bool Route::arrived(const Odometry& odom, double tolerance) const {
  return next_ + 1 >= poses_.size() && (odom.position - poses_.back().position).norm() < tolerance;
}

}  // namespace adit::agent::internal
