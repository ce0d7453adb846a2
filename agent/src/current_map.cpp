#include "current_map.hpp"

#include <algorithm>
#include <vector>

namespace adit::agent::internal {
namespace {

// Margin around the poses (and the robot) of the region the reach checker covers, m.
constexpr double kReachPad = 3.0;

// The platform with its body's radius grown by `extra` metres.
core::PlatformLimits with_reach(core::PlatformLimits limits, double extra) {
  limits.radius += extra;
  return limits;
}

}  // namespace

mapping::Box checker_region(const core::Vec3& lo, const core::Vec3& hi, double pad,
                            const mapping::Box& prior, const core::PlatformLimits& limits,
                            double resolution) {
  // Below and above: what exact_at needs of a point at the map's floor or roof (the camera's
  // reach included), with a voxel to spare.
  const auto reach = mapping::CollisionChecker::exact_reach(limits, resolution);
  const double below = reach.down + limits.camera_z_max + resolution;
  const double above = reach.up + limits.camera_z_max + resolution;
  return mapping::Box{
      core::Vec3(lo.x() - pad, lo.y() - pad, std::min(lo.z(), prior.min.z()) - below),
      core::Vec3(hi.x() + pad, hi.y() + pad, std::max(hi.z(), prior.max.z()) + above)};
}

CurrentMap::CurrentMap(mapping::OccupancyMap prior, const core::PlatformLimits& limits,
                       const AgentConfig& config)
    : limits_(limits), config_(config), current_(std::move(prior)) {
  current_.set_sensor_model({config_.map_hit_probability, config_.map_miss_probability,
                             config_.map_clamp_min, config_.map_clamp_max});
  prior_bounds_ = current_.bounds().value_or(mapping::Box{});
}

void CurrentMap::update_now(const Odometry& odom, const RobotBackend& robot) {
  last_update_s_ = -std::numeric_limits<double>::infinity();
  update(odom, robot);
}

void CurrentMap::update(const Odometry& odom, const RobotBackend& robot) {
  if (odom.stamp_s - last_update_s_ < 1.0 / config_.map_update_hz) return;
  const auto scan = robot.latest_scan();
  if (!scan) return;
  last_update_s_ = odom.stamp_s;
  const auto stride = static_cast<std::size_t>(config_.map_scan_stride);
  std::vector<core::Vec3> points;
  points.reserve(scan->points.size() / stride + 1);
  for (std::size_t i = 0; i < scan->points.size(); i += stride) points.push_back(scan->points[i]);
  // Beams that saw nothing clear the space up to the sensor's range (capped as the returns).
  std::vector<core::Vec3> no_returns;
  if (scan->max_range > 0.0) {
    for (std::size_t i = 0; i < scan->no_returns.size(); i += stride) {
      no_returns.push_back(scan->no_returns[i]);
    }
  }
  const double range = scan->max_range > 0.0 ? std::min(config_.map_max_range, scan->max_range)
                                             : config_.map_max_range;
  current_.insert_scan(scan->origin, points, range, no_returns);
  ++revision_;
  // The box holds the two route pieces ahead (up to 2 segment lengths), the way driven until
  // the next update, and exact_at's margin (~2 m), over M_H's height; a check outside it falls
  // back to the whole-map checker (a rebuild per map update: slow, never wrong).
  const double reach =
      2.0 * config_.segment_length + config_.navigation_speed / config_.map_update_hz + 2.0;
  local_ = std::make_unique<mapping::CollisionChecker>(
      current_, limits_,
      checker_region(odom.position, odom.position, reach, prior_bounds_, limits_, resolution()));
}

const mapping::CollisionChecker& CurrentMap::whole_checker() {
  if (!whole_ || whole_revision_ != revision_) {
    whole_ = std::make_unique<mapping::CollisionChecker>(current_, limits_);
    whole_revision_ = revision_;
  }
  return *whole_;
}

const mapping::CollisionChecker& CurrentMap::checker_for(const core::Path& points) {
  if (local_ && std::all_of(points.begin(), points.end(),
                            [&](const core::Vec3& p) { return local_->exact_at(p); })) {
    return *local_;
  }
  return whole_checker();
}

std::optional<core::Vec3> CurrentMap::body_point(const core::Vec3& camera) {
  const mapping::CollisionChecker& checker = checker_for({camera});
  if (limits_.kind != core::PlatformKind::kGround) {
    return checker.is_free(camera) ? std::optional<core::Vec3>(camera) : std::nullopt;
  }
  return checker.valid_position(camera, limits_.camera_z_max + current_.resolution());
}

mapping::CollisionChecker CurrentMap::reach_checker(const core::Path& points, double extra) const {
  core::Vec3 lo = points.front();
  core::Vec3 hi = points.front();
  for (const core::Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return mapping::CollisionChecker(
      current_, with_reach(limits_, extra),
      checker_region(lo, hi, kReachPad, prior_bounds_, limits_, resolution()));
}

}  // namespace adit::agent::internal
