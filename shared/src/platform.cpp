#include "adit/core/platform.hpp"

#include "adit/core/geometry.hpp"

#include <stdexcept>
#include <string>

namespace adit::core {

std::string_view to_string(PlatformKind kind) {
  return kind == PlatformKind::kGround ? "ground" : "aerial";
}

PlatformKind platform_kind_from_string(std::string_view name) {
  if (name == "ground") return PlatformKind::kGround;
  if (name == "aerial") return PlatformKind::kAerial;
  throw std::invalid_argument("unknown platform '" + std::string(name) +
                              "'; accepted: ground, aerial");
}

void PlatformLimits::validate() const {
  const auto positive = [](double v, const char* field) {
    require_finite(v, field);
    if (v <= 0.0) {
      throw std::invalid_argument(std::string(field) + " must be > 0, got " + std::to_string(v));
    }
  };
  positive(max_speed, "platform max_speed");
  positive(max_accel, "platform max_accel");
  positive(max_yaw_rate, "platform max_yaw_rate");
  positive(radius, "platform radius");
  positive(height, "platform height");
  require_finite(camera_z_min, "platform camera_z_min");
  require_finite(camera_z_max, "platform camera_z_max");
  if (camera_z_min < 0.0 || camera_z_min > camera_z_max || camera_z_max > kMaxCameraZ) {
    throw std::invalid_argument(
        "platform camera heights [camera_z_min, camera_z_max] = [" + std::to_string(camera_z_min) +
        ", " + std::to_string(camera_z_max) +
        "] m; accepted: 0 <= camera_z_min <= camera_z_max <= " + std::to_string(kMaxCameraZ));
  }
}

PlatformLimits PlatformLimits::quadruped() { return PlatformLimits{}; }

PlatformLimits PlatformLimits::aerial() {
  PlatformLimits p;
  p.kind = PlatformKind::kAerial;
  p.camera_z_min = 0.5;
  p.camera_z_max = 10.0;
  p.max_speed = 1.5;
  p.max_accel = 1.5;
  p.max_yaw_rate = 1.5;
  p.radius = 0.35;
  p.height = 0.3;
  return p;
}

}  // namespace adit::core
