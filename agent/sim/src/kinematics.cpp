#include "adit/sim/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::sim {

Kinematics::Kinematics(const core::PlatformLimits& limits) : limits_(limits) { limits_.validate(); }

double Kinematics::clamp_height(double z, double floor_z) const {
  if (limits_.kind != core::PlatformKind::kGround) return z;
  return std::clamp(z, floor_z + limits_.camera_z_min, floor_z + limits_.camera_z_max);
}

BodyState Kinematics::step(const BodyState& state, const core::Vec3& velocity, double yaw_rate,
                           double floor_z, double dt) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("kinematics step dt = " + std::to_string(dt) +
                                " s; accepted: finite and > 0");
  }
  core::Vec3 target = velocity;
  if (const double speed = target.norm(); speed > limits_.max_speed) {
    target *= limits_.max_speed / speed;
  }
  core::Vec3 change = target - state.velocity;
  if (const double dv = change.norm(); dv > limits_.max_accel * dt) {
    change *= limits_.max_accel * dt / dv;
  }
  BodyState next = state;
  next.velocity = state.velocity + change;
  next.yaw_rate = std::clamp(yaw_rate, -limits_.max_yaw_rate, limits_.max_yaw_rate);
  next.position = state.position + next.velocity * dt;
  next.yaw = core::wrap_angle(state.yaw + next.yaw_rate * dt);
  if (limits_.kind == core::PlatformKind::kGround) {
    const double z = clamp_height(next.position.z(), floor_z);
    if (z != next.position.z()) {
      next.position.z() = z;
      next.velocity.z() = 0.0;
    }
  }
  return next;
}

}  // namespace adit::sim
