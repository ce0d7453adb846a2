#pragma once

#include "adit/agent/robot_backend.hpp"
#include "adit/sim/ray_caster.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <random>
#include <vector>

namespace adit::sim {

/// A spinning multi-beam LiDAR (default: Ouster OS-0-like, 32 x 512 at 10 Hz, 90 deg FOV).
struct LidarConfig {
  int beams{32};                      ///< vertical channels, [1, 1024]
  int columns{512};                   ///< horizontal samples per sweep, [1, 65536]
  double vertical_min_deg{-45.0};     ///< lowest beam elevation, deg
  double vertical_max_deg{45.0};      ///< highest beam elevation, deg
  double min_range{0.3};              ///< m
  double max_range{50.0};             ///< m
  double rate_hz{10.0};               ///< sweeps per second
  double range_noise_std{0.01};       ///< Gaussian range noise, m (0 = exact)
  core::Vec3 offset{0.0, 0.0, 0.15};  ///< sensor position in the body frame, m

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
};

/// A depth camera (default: the paper's 69.5 x 45 deg, 160 x 100 px at 5 Hz).
struct DepthCameraConfig {
  int width{160};                 ///< pixels, [2, 16384]
  int height{100};                ///< pixels, [2, 16384]
  double hfov_deg{69.5};          ///< horizontal field of view, (0, 180) deg
  double vfov_deg{45.0};          ///< vertical field of view, (0, 180) deg
  double min_range{0.2};          ///< m
  double max_range{10.0};         ///< m
  double rate_hz{5.0};            ///< images per second
  double depth_noise_std{0.005};  ///< Gaussian depth noise at zero depth, m (0 = exact)
  /// Growth of the depth noise with depth, 1/m: sigma(z) = depth_noise_std +
  /// depth_noise_quadratic * z^2 (structured light / stereo; 0 = constant, as before).
  double depth_noise_quadratic{0.0};
  /// Pixels that see the surface at an incidence (angle between ray and surface normal, from
  /// the neighbouring pixels' points) above this return no depth, deg; 90 = no grazing holes.
  double grazing_limit_deg{90.0};
  /// Share of the surface, in world-fixed cubes of `dark_patch_m`, that returns no depth
  /// (dark or wet rock), [0, 1]; 0 = none.
  double dark_fraction{0.0};
  double dark_patch_m{0.3};  ///< edge of the dark patches' cubes, m (> 0)
  double pitch_deg{0.0};     ///< camera tilt about the body y axis, deg (+ = up)

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
  /// Pinhole intrinsics of this configuration.
  [[nodiscard]] agent::CameraIntrinsics intrinsics() const;
};

/// Samples LiDAR sweeps by ray casting. Immutable; `scan` is thread-safe given its own `rng`.
class Lidar {
 public:
  /// Validates the configuration (std::invalid_argument) and tabulates the beam directions.
  explicit Lidar(const LidarConfig& config);
  /// The validated configuration.
  [[nodiscard]] const LidarConfig& config() const { return config_; }
  /// One sweep from the body pose (`position`, `yaw`): world-frame returns, stamped `stamp_s`.
  [[nodiscard]] agent::PointCloud scan(const RayCaster& world, const core::Vec3& position,
                                       double yaw, double stamp_s, std::uint64_t sequence,
                                       std::mt19937_64& rng) const;

 private:
  LidarConfig config_;
  std::vector<Eigen::Vector3f> body_directions_;  // unit, body frame
};

/// Renders depth images by ray casting. Immutable; `render` is thread-safe given its `rng`.
class DepthCamera {
 public:
  /// Validates the configuration (std::invalid_argument) and tabulates the pixel rays.
  explicit DepthCamera(const DepthCameraConfig& config);
  /// The validated configuration.
  [[nodiscard]] const DepthCameraConfig& config() const { return config_; }
  /// The optical-frame pose of the camera on a body at (`position`, `yaw`).
  [[nodiscard]] Eigen::Isometry3d world_from_camera(const core::Vec3& position, double yaw) const;
  /// One image from the camera pose `world_from_camera`, stamped `stamp_s`.
  [[nodiscard]] agent::DepthImage render(const RayCaster& world,
                                         const Eigen::Isometry3d& world_from_camera, double stamp_s,
                                         std::uint64_t sequence, std::mt19937_64& rng) const;

 private:
  DepthCameraConfig config_;
  agent::CameraIntrinsics intrinsics_;
  std::vector<Eigen::Vector3f> optical_rays_;  // unit, optical frame, row-major
};

}  // namespace adit::sim
