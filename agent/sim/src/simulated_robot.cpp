#include "adit/sim/simulated_robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

namespace adit::sim {
namespace internal {
namespace {

void require_non_negative(double v, const char* field) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(v) +
                                "; accepted: finite and >= 0");
  }
}

std::shared_ptr<const World> require_world(std::shared_ptr<const World> world) {
  if (!world) throw std::invalid_argument("simulated robot: world is null; pass a World");
  return world;
}

}  // namespace
}  // namespace internal

void SimulationConfig::validate() const {
  if (!(step_s > 0.0) || !std::isfinite(step_s) || step_s > 1.0) {
    throw std::invalid_argument("simulation step_s = " + std::to_string(step_s) +
                                "; accepted: (0, 1] s");
  }
  internal::require_non_negative(speed, "simulation speed");
  internal::require_non_negative(command_timeout_s, "simulation command_timeout_s");
  internal::require_non_negative(battery_drain_per_s, "simulation battery_drain_per_s");
  internal::require_non_negative(battery_drain_per_m, "simulation battery_drain_per_m");
  if (!(pose_gain > 0.0) || !std::isfinite(pose_gain)) {
    throw std::invalid_argument("simulation pose_gain = " + std::to_string(pose_gain) +
                                "; accepted: finite and > 0");
  }
  lidar.validate();
  camera.validate();
}

SimulatedRobot::SimulatedRobot(std::shared_ptr<const World> world,
                               const core::PlatformLimits& limits, const core::ViewPose& start,
                               const SimulationConfig& config)
    : world_(internal::require_world(std::move(world))),
      kinematics_(limits),
      config_((config.validate(), config)),
      lidar_(config_.lidar),
      camera_(config_.camera),
      rng_(config_.seed) {
  core::require_finite(start.position, "simulated robot start position");
  core::require_finite(start.yaw, "simulated robot start yaw");
  state_.position = start.position;
  state_.yaw = core::wrap_angle(start.yaw);
  if (limits.kind == core::PlatformKind::kGround) {
    floor_z_ = world_->floor_below(start.position, 10.0).value_or(start.position.z());
    state_.position.z() = kinematics_.clamp_height(start.position.z(), floor_z_);
  }
  sense();
}

const core::PlatformLimits& SimulatedRobot::limits() const { return kinematics_.limits(); }

double SimulatedRobot::now() const {
  const std::lock_guard lock(mutex_);
  return static_cast<double>(steps_) * config_.step_s;
}

void SimulatedRobot::wait_until(double t_s) {
  core::require_finite(t_s, "wait_until time");
  for (;;) {
    std::chrono::steady_clock::time_point due;
    {
      const std::lock_guard lock(mutex_);
      if (static_cast<double>(steps_) * config_.step_s >= t_s - 1e-9) return;
      step_once();
      if (config_.speed == 0.0) continue;
      // Pace the simulated clock to `speed` x the wall clock from the first paced step.
      const double sim_now = static_cast<double>(steps_) * config_.step_s;
      if (!pace_wall_start_) {
        pace_wall_start_ = std::chrono::steady_clock::now();
        pace_sim_start_s_ = sim_now - config_.step_s;
      }
      due = *pace_wall_start_ +
            std::chrono::duration_cast<std::chrono::nanoseconds>(
                std::chrono::duration<double>((sim_now - pace_sim_start_s_) / config_.speed));
    }
    std::this_thread::sleep_until(due);
  }
}

agent::Odometry SimulatedRobot::odometry() const {
  const std::lock_guard lock(mutex_);
  agent::Odometry odom;
  odom.stamp_s = static_cast<double>(steps_) * config_.step_s;
  odom.position = state_.position;
  odom.yaw = state_.yaw;
  odom.velocity = state_.velocity;
  odom.yaw_rate = state_.yaw_rate;
  return odom;
}

std::shared_ptr<const agent::PointCloud> SimulatedRobot::latest_scan() const {
  const std::lock_guard lock(mutex_);
  return scan_;
}

std::shared_ptr<const agent::DepthImage> SimulatedRobot::latest_depth() const {
  const std::lock_guard lock(mutex_);
  return depth_;
}

double SimulatedRobot::battery() const {
  const std::lock_guard lock(mutex_);
  return battery_;
}

void SimulatedRobot::command_velocity(const agent::VelocityCommand& command) {
  core::require_finite(command.linear, "velocity command linear");
  core::require_finite(command.yaw_rate, "velocity command yaw_rate");
  const std::lock_guard lock(mutex_);
  command_kind_ = CommandKind::kVelocity;
  velocity_command_ = command;
  command_stamp_s_ = static_cast<double>(steps_) * config_.step_s;
}

void SimulatedRobot::command_pose(const core::ViewPose& target) {
  core::require_finite(target.position, "pose command position");
  core::require_finite(target.yaw, "pose command yaw");
  const std::lock_guard lock(mutex_);
  command_kind_ = CommandKind::kPose;
  pose_command_ = target;
  command_stamp_s_ = static_cast<double>(steps_) * config_.step_s;
}

void SimulatedRobot::stop() {
  const std::lock_guard lock(mutex_);
  command_kind_ = CommandKind::kNone;
}

void SimulatedRobot::step(double dt) {
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("simulation step dt = " + std::to_string(dt) +
                                " s; accepted: finite and >= 0");
  }
  const auto n = static_cast<std::uint64_t>(std::ceil(dt / config_.step_s - 1e-9));
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::lock_guard lock(mutex_);  // per step, so readers are not held off for long
    step_once();
  }
}

std::uint64_t SimulatedRobot::contacts() const {
  const std::lock_guard lock(mutex_);
  return contacts_;
}

double SimulatedRobot::distance_travelled() const {
  const std::lock_guard lock(mutex_);
  return travelled_m_;
}

std::uint64_t SimulatedRobot::rays_cast() const {
  const std::lock_guard lock(mutex_);
  return rays_;
}

void SimulatedRobot::step_once() {
  const double dt = config_.step_s;
  const double t = static_cast<double>(steps_) * dt;
  const core::PlatformLimits& lim = kinematics_.limits();
  core::Vec3 velocity = core::Vec3::Zero();
  double yaw_rate = 0.0;
  if (battery_ > 0.0 && command_kind_ == CommandKind::kVelocity &&
      (config_.command_timeout_s == 0.0 || t - command_stamp_s_ <= config_.command_timeout_s)) {
    velocity = velocity_command_.linear;
    if (velocity_command_.frame == agent::CommandFrame::kBody) {
      velocity = Eigen::AngleAxisd(state_.yaw, core::Vec3::UnitZ()) * velocity;
    }
    yaw_rate = velocity_command_.yaw_rate;
  } else if (battery_ > 0.0 && command_kind_ == CommandKind::kPose) {
    core::Vec3 goal = pose_command_.position;
    goal.z() = kinematics_.clamp_height(goal.z(), floor_z_);
    const core::Vec3 error = goal - state_.position;
    const double distance = error.norm();
    if (distance > 1e-9) {
      // Proportional, and never faster than allows braking to a stop at the goal.
      const double speed = std::min(
          {config_.pose_gain * distance, std::sqrt(2.0 * lim.max_accel * distance), lim.max_speed});
      velocity = error * (speed / distance);
    }
    // Turn to the goal heading as fast as allowed, without overshooting it within a step.
    yaw_rate = std::clamp(core::wrap_angle(pose_command_.yaw - state_.yaw) / dt, -lim.max_yaw_rate,
                          lim.max_yaw_rate);
  }
  BodyState next = kinematics_.step(state_, velocity, yaw_rate, floor_z_, dt);
  double next_floor = floor_z_;
  bool blocked = false;
  if (lim.kind == core::PlatformKind::kGround) {
    const core::Vec3 probe(next.position.x(), next.position.y(), floor_z_ + lim.camera_z_max);
    if (const auto floor = world_->floor_below(probe, lim.camera_z_max + 2.0)) {
      next_floor = *floor;
      next.position.z() = kinematics_.clamp_height(next.position.z(), next_floor);
    } else {
      blocked = true;  // no floor: the robot would walk off the world
    }
  }
  if (!blocked && next.position != state_.position) {
    blocked = world_->in_collision(next.position, lim);
  }
  if (blocked) {
    ++contacts_;
    next.position = state_.position;
    next.velocity.setZero();
    next_floor = floor_z_;
  }
  const double moved = (next.position - state_.position).norm();
  travelled_m_ += moved;
  battery_ = std::max(
      0.0, battery_ - config_.battery_drain_per_s * dt - config_.battery_drain_per_m * moved);
  state_ = next;
  floor_z_ = next_floor;
  ++steps_;
  sense();
}

void SimulatedRobot::sense() {
  const double t = static_cast<double>(steps_) * config_.step_s;
  // Sensors fire at t = k / rate, k = 0, 1, 2, ...; the first sample is taken at start.
  if (config_.lidar_enabled &&
      static_cast<double>(scan_count_) <= t * config_.lidar.rate_hz + 1e-9) {
    scan_count_ = static_cast<std::uint64_t>(std::floor(t * config_.lidar.rate_hz + 1e-9)) + 1;
    scan_ = std::make_shared<const agent::PointCloud>(
        lidar_.scan(world_->caster(), state_.position, state_.yaw, t, scan_count_, rng_));
    rays_ += static_cast<std::uint64_t>(config_.lidar.beams * config_.lidar.columns);
  }
  if (config_.camera_enabled &&
      static_cast<double>(image_count_) <= t * config_.camera.rate_hz + 1e-9) {
    image_count_ = static_cast<std::uint64_t>(std::floor(t * config_.camera.rate_hz + 1e-9)) + 1;
    depth_ = std::make_shared<const agent::DepthImage>(
        camera_.render(world_->caster(), camera_.world_from_camera(state_.position, state_.yaw), t,
                       image_count_, rng_));
    rays_ += static_cast<std::uint64_t>(config_.camera.width * config_.camera.height);
  }
}

}  // namespace adit::sim
