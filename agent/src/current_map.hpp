#pragma once

#include "adit/agent/agent_config.hpp"
#include "adit/agent/robot_backend.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "adit/mapping/collision_checker.hpp"
#include "adit/mapping/occupancy_map.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

namespace adit::agent::internal {

/// The current map M_C of one assignment: M_H plus the LiDAR scans of this run, with the
/// collision checkers the executor's phases query over it.
///
/// Two checkers: one over the whole of M_C (plans; rebuilt when a query needs it after a scan
/// changed M_C), and a local one over a box around the robot rebuilt at each map update (the
/// per-tick checks; a point it does not answer exactly goes to the whole one). Not
/// thread-safe: the executor's thread calls every member. `limits` and `config` must outlive it.
class CurrentMap {
 public:
  /// Starts as `prior` (M_H) with the config's sensor model.
  CurrentMap(mapping::OccupancyMap prior, const core::PlatformLimits& limits,
             const AgentConfig& config);

  /// Inserts the newest scan (every `map_scan_stride`-th point and no-return beam) when
  /// 1 / `map_update_hz` has passed since the last update; nothing when the robot has no scan.
  void update(const Odometry& odom, const RobotBackend& robot);
  /// The same at once, whatever the rate: the freshest M_C for a repair or a re-plan.
  void update_now(const Odometry& odom, const RobotBackend& robot);
  /// Robot time of the last update, s (-inf before the first).
  [[nodiscard]] double last_update_s() const { return last_update_s_; }

  /// The checker over the whole of M_C as it is now.
  [[nodiscard]] const mapping::CollisionChecker& whole_checker();
  /// The local checker when it answers exactly at every point, else `whole_checker()`.
  [[nodiscard]] const mapping::CollisionChecker& checker_for(const core::Path& points);
  /// The body point the map checks for a camera position (ground: the floor under it within
  /// the camera's height range; aerial: the position itself when free); nullopt when none.
  [[nodiscard]] std::optional<core::Vec3> body_point(const core::Vec3& camera);
  /// A checker over the region of M_C around `points` (m) for the body's radius grown by
  /// `extra` (m).
  [[nodiscard]] mapping::CollisionChecker reach_checker(const core::Path& points,
                                                        double extra) const;

  [[nodiscard]] const mapping::OccupancyMap& map() const { return current_; }
  [[nodiscard]] double resolution() const { return current_.resolution(); }

 private:
  const core::PlatformLimits& limits_;
  const AgentConfig& config_;
  mapping::OccupancyMap current_;
  std::uint64_t revision_{0};  // counts the scans inserted into `current_`
  mapping::Box prior_bounds_;  // M_H's box: the height range of the local checker
  std::unique_ptr<mapping::CollisionChecker> whole_;
  std::uint64_t whole_revision_{0};
  std::unique_ptr<mapping::CollisionChecker> local_;
  double last_update_s_{-std::numeric_limits<double>::infinity()};
};

/// The region of a checker over M_C (voxels of `resolution`, m) that holds `lo`..`hi` with `pad`
/// metres beside, over M_H's height `prior` (and the points') with the checker's exact reach
/// and the camera's above and below: points near the map's floor and roof keep their exact
/// answers (CollisionChecker::exact_at, exact_reach).
/// The checker keeps only the region's part over the map.
[[nodiscard]] mapping::Box checker_region(const core::Vec3& lo, const core::Vec3& hi, double pad,
                                          const mapping::Box& prior,
                                          const core::PlatformLimits& limits, double resolution);

}  // namespace adit::agent::internal
