#pragma once

#include "adit/agent/robot_backend.hpp"
#include "adit/sim/kinematics.hpp"
#include "adit/sim/sensors.hpp"
#include "adit/sim/world.hpp"

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

namespace adit::sim {

/// How a simulated robot runs: clock, sensors, noise seed, command timeout, battery.
struct SimulationConfig {
  double step_s{0.01};    ///< fixed integration step of the simulated clock, s (> 0)
  double speed{0.0};      ///< simulated seconds per wall second when paced; 0 = as fast as possible
  std::uint64_t seed{1};  ///< seed of every noise source (same seed -> same samples)
  bool lidar_enabled{true};       ///< false: no LiDAR sweeps (latest_scan() stays at none)
  bool camera_enabled{true};      ///< false: no depth images
  LidarConfig lidar;              ///< the LiDAR (default Ouster OS-0-like, 32 x 512 at 10 Hz)
  DepthCameraConfig camera;       ///< the depth camera (default 160 x 100 at 5 Hz, 69.5 x 45 deg)
  double command_timeout_s{0.5};  ///< brake to a stop after this long without a command, s
  double battery_drain_per_s{1.0 / 7200.0};  ///< state-of-charge lost per second (2 h idle)
  double battery_drain_per_m{1.0 / 5000.0};  ///< state-of-charge lost per metre travelled
  double pose_gain{2.0};  ///< pose command: commanded speed per metre of error, 1/s

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;
};

/// A robot simulated in a true world: kinematics with limits, LiDAR and depth camera by ray
/// casting at their rates, a battery, and a simulated clock stepped in fixed increments.
///
/// Time only advances in `step` / `wait_until` (lockstep): with `speed == 0` as fast as the
/// CPU allows, otherwise paced to `speed` x real time. Deterministic: the same world,
/// configuration, seed and command sequence give identical samples. A step that would bring
/// the body into contact with the world does not move it (velocity zeroed) and is counted in
/// `contacts()`. Odometry is the true pose. An empty battery (0) holds the robot still.
/// Thread-safe (one internal mutex, taken per step).
class SimulatedRobot final : public agent::RobotBackend {
 public:
  /// Places the robot at `start` (a ground robot's z is clamped to its camera height range
  /// above the floor). Throws std::invalid_argument for a null world, bad limits or config,
  /// or a non-finite start pose.
  SimulatedRobot(std::shared_ptr<const World> world, const core::PlatformLimits& limits,
                 const core::ViewPose& start, const SimulationConfig& config = {});

  [[nodiscard]] const core::PlatformLimits& limits() const override;
  [[nodiscard]] double now() const override;
  void wait_until(double t_s) override;
  [[nodiscard]] agent::Odometry odometry() const override;
  [[nodiscard]] std::shared_ptr<const agent::PointCloud> latest_scan() const override;
  [[nodiscard]] std::shared_ptr<const agent::DepthImage> latest_depth() const override;
  [[nodiscard]] double battery() const override;
  void command_velocity(const agent::VelocityCommand& command) override;
  void command_pose(const core::ViewPose& target) override;
  void stop() override;

  /// Advances the simulation by `dt` seconds (rounded up to whole steps of `step_s`), without
  /// pacing. Throws std::invalid_argument for a negative or non-finite `dt`.
  void step(double dt);

  /// The world the robot moves in.
  [[nodiscard]] const World& world() const { return *world_; }
  /// Steps refused because the body would have touched the world.
  [[nodiscard]] std::uint64_t contacts() const;
  /// Distance travelled so far, m.
  [[nodiscard]] double distance_travelled() const;
  /// Rays cast so far by the LiDAR and the camera.
  [[nodiscard]] std::uint64_t rays_cast() const;

 private:
  void step_once();  // one fixed step; caller holds mutex_
  void sense();      // sensors due at the current time; caller holds mutex_

  std::shared_ptr<const World> world_;
  Kinematics kinematics_;
  SimulationConfig config_;
  Lidar lidar_;
  DepthCamera camera_;

  mutable std::mutex mutex_;
  std::mt19937_64 rng_;
  std::uint64_t steps_{0};
  BodyState state_;
  double floor_z_{0.0};
  enum class CommandKind { kNone, kVelocity, kPose };
  CommandKind command_kind_{CommandKind::kNone};
  agent::VelocityCommand velocity_command_;
  core::ViewPose pose_command_;
  double command_stamp_s_{0.0};
  double battery_{1.0};
  double travelled_m_{0.0};
  std::uint64_t contacts_{0};
  std::uint64_t rays_{0};
  std::uint64_t scan_count_{0};
  std::uint64_t image_count_{0};
  std::shared_ptr<const agent::PointCloud> scan_;
  std::shared_ptr<const agent::DepthImage> depth_;
  std::optional<std::chrono::steady_clock::time_point> pace_wall_start_;
  double pace_sim_start_s_{0.0};
};

}  // namespace adit::sim
