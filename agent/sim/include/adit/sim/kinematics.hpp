#pragma once

#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"

namespace adit::sim {

/// The kinematic state of a simulated body (world frame, SI units).
struct BodyState {
  core::Vec3 position{core::Vec3::Zero()};  ///< camera mount, m
  double yaw{0.0};                          ///< rad
  core::Vec3 velocity{core::Vec3::Zero()};  ///< m/s
  double yaw_rate{0.0};                     ///< rad/s
};

/// Platform kinematics with limits: a ground robot moves in the plane with its camera height
/// held within [camera_z_min, camera_z_max] above the floor; an aerial robot moves in 3D.
/// Speed is clamped to `max_speed` (3D norm), the velocity change per step to
/// `max_accel * dt`, and the yaw rate to `max_yaw_rate`. Immutable; thread-safe.
class Kinematics {
 public:
  /// Validates `limits` (std::invalid_argument).
  explicit Kinematics(const core::PlatformLimits& limits);
  /// The validated limits.
  [[nodiscard]] const core::PlatformLimits& limits() const { return limits_; }

  /// Advances `state` by `dt` (s, > 0) toward the world-frame velocity `velocity` (m/s) and
  /// `yaw_rate` (rad/s); `floor_z` (m) is the floor height under a ground robot (ignored for
  /// aerial ones). Throws std::invalid_argument for a non-positive or non-finite `dt`.
  [[nodiscard]] BodyState step(const BodyState& state, const core::Vec3& velocity, double yaw_rate,
                               double floor_z, double dt) const;

  /// `z` clamped to the camera height range above `floor_z` (ground); `z` itself (aerial).
  [[nodiscard]] double clamp_height(double z, double floor_z) const;

 private:
  core::PlatformLimits limits_;
};

}  // namespace adit::sim
