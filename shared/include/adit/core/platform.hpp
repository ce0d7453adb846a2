#pragma once

#include <string_view>

namespace adit::core {

/// Kind of robot: a ground robot (quadruped, planar + yaw) or an aerial one (full 3D).
enum class PlatformKind { kGround, kAerial };

/// Stable lower-case name ("ground", "aerial").
[[nodiscard]] std::string_view to_string(PlatformKind kind);
/// Parses "ground" / "aerial"; throws std::invalid_argument naming the accepted values.
[[nodiscard]] PlatformKind platform_kind_from_string(std::string_view name);

/// Motion and body limits of a platform (SI units). Validated by `validate()`.
///
/// Heights are above the floor under the robot. A ground robot stands on the floor and raises
/// or lowers its camera within [camera_z_min, camera_z_max]; the view planner and the
/// kinematics hold its camera there, and its body is a cylinder of `radius` and `height`. An
/// aerial robot flies in 3D: its body is a sphere of `radius` around the camera, and
/// [camera_z_min, camera_z_max] is the band of camera heights it is flown in (its flight
/// envelope above the floor). Nothing clamps a drone into the band (the collision checks keep
/// it off floor and roof); with `height` it bounds how far above and below the map's known
/// heights the agent's collision checks reach, so every field stays finite and small.
struct PlatformLimits {
  /// Highest camera height above the floor accepted, m (a stope's height; keeps the collision
  /// checks' regions within the map).
  static constexpr double kMaxCameraZ = 100.0;

  PlatformKind kind{PlatformKind::kGround};
  double camera_z_min{0.3};  ///< lowest camera height above the floor, m
  double camera_z_max{1.2};  ///< highest camera height above the floor, m
  double max_speed{1.0};     ///< m/s
  double max_accel{1.0};     ///< m/s^2
  double max_yaw_rate{1.0};  ///< rad/s
  double radius{0.4};        ///< body radius for collision checks (aerial: the sphere's), m
  double height{0.7};        ///< body height, m (ground: checked for collisions; aerial: its size)

  /// Throws std::invalid_argument naming the first non-finite or out-of-range field (camera
  /// heights must satisfy 0 <= camera_z_min <= camera_z_max <= kMaxCameraZ).
  void validate() const;

  /// A Spot-like quadruped.
  [[nodiscard]] static PlatformLimits quadruped();
  /// A small inspection drone (flown 0.5 to 10 m above the floor).
  [[nodiscard]] static PlatformLimits aerial();
};

}  // namespace adit::core
