#pragma once

#include "adit/agent/robot_backend.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace adit::agent {

/// Nearest obstacle point to a position (world frame, m); nullopt when none is near.
/// Called many times per solve from the controller's thread.
using ObstacleQuery = std::function<std::optional<core::Vec3>(const core::Vec3&)>;

/// Parameters of the receding-horizon tracker. Validated by `validate()`.
struct TrackingConfig {
  int horizon{15};              ///< prediction steps H
  double step_s{0.1};           ///< prediction step dt = the control period, s
  int iterations{4};            ///< Gauss-Newton iterations per solve (clearance is nonlinear)
  double weight_position{1.0};  ///< weight of |p_k - r_k|^2
  double weight_terminal{4.0};  ///< extra weight of the last step's position error
  double weight_smooth{0.3};  ///< weight of |v_k - v_{k-1}|^2 (and yaw-rate changes), incl. v_{-1}
  double weight_yaw{1.0};     ///< weight of the wrapped yaw error^2
  double weight_clearance{400.0};  ///< weight of max(0, clearance - d)^2
  double clearance{0.25};          ///< wanted gap between the body (radius) and obstacles, m

  /// Throws std::invalid_argument naming the first bad field and the accepted range.
  void validate() const;
};

/// Receding-horizon (MPC) tracking of a reference path under platform limits.
///
/// Model: the camera position integrates the commanded velocity, `p_{k+1} = p_k + dt v_k`,
/// and the heading the yaw rate. Decision variables are the H velocities and yaw rates.
/// Cost over the horizon: squared distance to a reference that moves along the given
/// path at the requested speed (arc-length parametrised, stopping at its end), plus a heavier
/// terminal term, a smoothness term on velocity changes (which also ties `v_0` to the
/// current velocity), the wrapped yaw error to the heading of the pose being approached,
/// and a clearance penalty `max(0, radius + clearance - d)^2` on the distance `d` from
/// each predicted position to the nearest obstacle (horizontal distance for a ground
/// robot). Every term is a squared residual and the positions are linear in the
/// velocities, so the problem is a small nonlinear least-squares problem (3H unknowns plus
/// H for the yaw) solved by Gauss-Newton with Eigen's LDLT (the clearance residuals are
/// linearised at each iterate), warm-started from the previous solution shifted by one
/// step. After each step a feasibility pass makes every `|v_k| <= max_speed`,
/// `|v_k - v_{k-1}| <= max_accel dt` and `|w_k| <= max_yaw_rate` hold exactly, so the
/// command returned always respects the platform's limits. A ground robot's vertical
/// velocity is limited the same way (it moves its camera height). The first step is
/// applied; the next call re-solves from the new state.
///
/// Not thread-safe: one instance per control loop.
class TrackingController {
 public:
  /// Throws std::invalid_argument when `limits` or `config` is invalid.
  TrackingController(core::PlatformLimits limits, TrackingConfig config);

  /// Command for the next step toward `reference` (at least one pose, all finite), walked at
  /// `speed` (m/s, > 0, capped by the platform); `obstacles` may be empty (no clearance
  /// term). The state is the robot's odometry (its stamp is not used); the command is in the
  /// world frame. Throws std::invalid_argument on an empty or non-finite reference, a
  /// non-finite state or a non-positive speed.
  [[nodiscard]] VelocityCommand solve(const Odometry& state, const core::PoseSequence& reference,
                                      double speed, const ObstacleQuery& obstacles);

  /// Positions predicted by the last solve (H entries, m), for logging and tests.
  [[nodiscard]] const core::Path& predicted() const { return predicted_; }

  /// Forgets the warm start (call when the reference jumps, e.g. on a new task).
  void reset();

  [[nodiscard]] const core::PlatformLimits& limits() const { return limits_; }
  [[nodiscard]] const TrackingConfig& config() const { return config_; }

 private:
  core::PlatformLimits limits_;
  TrackingConfig config_;
  std::vector<core::Vec3> velocities_;  // warm start, H entries
  core::Path predicted_;
};

}  // namespace adit::agent
