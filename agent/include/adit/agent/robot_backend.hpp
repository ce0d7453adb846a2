#pragma once

#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/utility.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

// The robot as the agent sees it. One interface, several mechanisms: the built-in simulator
// (adit::sim::SimulatedRobot), a ROS bridge (subscribe odometry / PointCloud2 / depth Image +
// CameraInfo, publish Twist; convert here and nowhere else), or a vendor SDK.
//
// Conventions (every implementation follows them):
// - World frame: x east, y north, z up, metres; the frame of the historical map.
// - Body frame: origin at the inspection camera's mount, x forward along the heading (yaw),
//   y left, z up; gravity-aligned (only yaw rotates it). Robot pose = camera mount pose.
// - Angles in radians; yaw about +z from +x, wrapped to (-pi, pi].
// - Time: seconds on the robot's clock (`now()`); every sample carries its stamp on it.

namespace adit::agent {

/// Odometry: the robot's pose and velocity in the world frame at `stamp_s`.
struct Odometry {
  double stamp_s{0.0};                      ///< robot clock, s
  core::Vec3 position{core::Vec3::Zero()};  ///< camera mount position, world frame, m
  double yaw{0.0};                          ///< heading, rad
  core::Vec3 velocity{core::Vec3::Zero()};  ///< world frame, m/s
  double yaw_rate{0.0};                     ///< rad/s

  /// The pose as a view pose (position + yaw).
  [[nodiscard]] core::ViewPose pose() const { return {position, yaw}; }
};

/// One LiDAR sweep, already transformed into the world frame with the pose at `stamp_s`.
struct PointCloud {
  double stamp_s{0.0};                    ///< robot clock at the end of the sweep, s
  std::uint64_t sequence{0};              ///< 1 for the first sweep, +1 per sweep
  core::Vec3 origin{core::Vec3::Zero()};  ///< sensor position, world frame, m
  std::vector<core::Vec3> points;         ///< returns only (no-return beams omitted), m
  /// Unit directions (world frame) of the beams that saw nothing within `max_range`: space
  /// known free up to it. Empty when the sensor does not say.
  std::vector<core::Vec3> no_returns;
  double max_range{0.0};  ///< m, the sensor's range; 0 when unknown (no_returns then unused)
};

/// Pinhole intrinsics of a depth image (pixels); optical frame x right, y down, z forward.
struct CameraIntrinsics {
  int width{0};           ///< pixels
  int height{0};          ///< pixels
  double fx{0.0};         ///< focal length, pixels
  double fy{0.0};         ///< focal length, pixels
  double cx{0.0};         ///< principal point, pixels
  double cy{0.0};         ///< principal point, pixels
  double min_range{0.0};  ///< m: no returns nearer than this
  double max_range{0.0};  ///< m: no returns farther than this

  /// Unit ray through pixel centre (u, v) in the optical frame.
  [[nodiscard]] Eigen::Vector3d ray(double u, double v) const;
};

/// One depth image with the camera pose at its stamp.
///
/// `depth` is row-major (`v * width + u`), z-depth along the optical axis in metres
/// (not the range along the ray), 0 where there is no return (out of range or no surface).
struct DepthImage {
  double stamp_s{0.0};        ///< robot clock, s
  std::uint64_t sequence{0};  ///< 1 for the first image, +1 each
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d world_from_camera{Eigen::Isometry3d::Identity()};  ///< optical frame pose
  std::vector<float> depth;                                            ///< m, 0 = no return

  /// Depth at pixel (u, v), m (0 = no return); throws std::out_of_range outside the image or
  /// when `depth` holds fewer than width x height values.
  [[nodiscard]] float at(int u, int v) const;
  /// World-frame point of pixel (u, v), or nullopt where there is no return; throws
  /// std::out_of_range as `at`.
  [[nodiscard]] std::optional<core::Vec3> point(int u, int v) const;
  /// The same pixels and intrinsics as the core library's depth image.
  [[nodiscard]] core::DepthImage to_core() const;
};

/// Frame in which a velocity command is expressed.
enum class CommandFrame { kWorld, kBody };

/// A velocity command: linear velocity (m/s) in `frame` and yaw rate (rad/s).
///
/// The backend clamps it to the platform limits (speed, acceleration, yaw rate); a ground
/// robot uses `linear.z` to raise or lower its camera within [camera_z_min, camera_z_max]
/// above the floor and otherwise moves in the plane.
struct VelocityCommand {
  core::Vec3 linear{core::Vec3::Zero()};  ///< m/s
  double yaw_rate{0.0};                   ///< rad/s
  CommandFrame frame{CommandFrame::kWorld};
};

/// The robot behind the agent: sensors, odometry, motion commands, battery and clock.
///
/// Thread-safety: every method may be called concurrently from any thread (implementations
/// lock internally). Lifetime: the backend outlives the agent's use of it; sensor samples are
/// immutable and shared (`shared_ptr<const ...>`), so a caller may keep one as long as it
/// likes. Commands: the newest command (velocity or pose) replaces the previous one. A
/// velocity command expires after the backend's command timeout (the simulator's
/// `SimulationConfig::command_timeout_s`), after which the robot brakes to a stop, so send
/// velocity commands at >= 5 Hz; a pose command holds until replaced or `stop()`.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;

  /// The platform's kinematic and body limits (constant for the backend's lifetime).
  [[nodiscard]] virtual const core::PlatformLimits& limits() const = 0;
  /// The robot clock, seconds (monotonic; a simulator's starts at 0).
  [[nodiscard]] virtual double now() const = 0;
  /// Blocks until `now() >= t_s`. A simulator advances its world to `t_s` (lockstep,
  /// deterministic; paced to its speed factor); a real robot sleeps. Returns at once when
  /// `t_s <= now()`; throws std::invalid_argument for a non-finite `t_s`.
  virtual void wait_until(double t_s) = 0;

  /// The newest odometry.
  [[nodiscard]] virtual Odometry odometry() const = 0;
  /// The newest LiDAR sweep (world frame), or nullptr before the first one.
  [[nodiscard]] virtual std::shared_ptr<const PointCloud> latest_scan() const = 0;
  /// The newest depth image with its camera pose, or nullptr before the first one.
  [[nodiscard]] virtual std::shared_ptr<const DepthImage> latest_depth() const = 0;
  /// State of charge in [0, 1].
  [[nodiscard]] virtual double battery() const = 0;

  /// Commands a velocity (clamped to the limits); throws std::invalid_argument when a
  /// component is not finite.
  virtual void command_velocity(const VelocityCommand& command) = 0;
  /// Commands a pose to reach with the backend's own controller within the limits (a vendor
  /// "go to"); a ground robot clamps `z` to its camera height range. Throws
  /// std::invalid_argument when a component is not finite.
  virtual void command_pose(const core::ViewPose& target) = 0;
  /// Brakes to a stop within the acceleration limit and holds (cancels any command).
  virtual void stop() = 0;
};

}  // namespace adit::agent
