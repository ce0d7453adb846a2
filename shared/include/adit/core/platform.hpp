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
struct PlatformLimits {
  PlatformKind kind{PlatformKind::kGround};
  double camera_z_min{0.3};  ///< lowest camera height above the floor, m (ground only)
  double camera_z_max{1.2};  ///< highest camera height above the floor, m (ground only)
  double max_speed{1.0};     ///< m/s
  double max_accel{1.0};     ///< m/s^2
  double max_yaw_rate{1.0};  ///< rad/s
  double radius{0.4};        ///< body radius for collision checks, m
  double height{0.7};        ///< body height for collision checks, m (ground only)

  /// Throws std::invalid_argument naming the first non-finite or out-of-range field.
  void validate() const;

  /// A Spot-like quadruped.
  [[nodiscard]] static PlatformLimits quadruped();
  /// A small inspection drone.
  [[nodiscard]] static PlatformLimits aerial();
};

}  // namespace adit::core
