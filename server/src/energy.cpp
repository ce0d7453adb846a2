#include "adit/server/energy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::server {

EnergyModel EnergyModel::quadruped() {
  constexpr double kStandby = 1.0 / (180.0 * 60.0);  // Spot: 180 min standby
  // 90 min walking at 1 m/s: per second 1 / 5400 = standby + per metre x 1 m/s.
  return EnergyModel{kStandby, kStandby, kStandby, 0.2};
}

EnergyModel EnergyModel::aerial() {
  constexpr double kHover = 1.0 / (12.0 * 60.0);  // about 12 min of flight
  return EnergyModel{0.0, kHover, kHover, 0.3};
}

EnergyModel EnergyModel::for_platform(core::PlatformKind kind) {
  return kind == core::PlatformKind::kAerial ? aerial() : quadruped();
}

void EnergyModel::validate() const {
  const auto check = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(std::string("energy model ") + name +
                                  " must be finite and >= 0, got " + std::to_string(v));
    }
  };
  check(per_metre, "per_metre");
  check(per_second_moving, "per_second_moving");
  check(per_second_still, "per_second_still");
  check(reserve, "reserve");
  if (reserve >= 1.0) {
    throw std::invalid_argument("energy model reserve must be below 1 (a full battery), got " +
                                std::to_string(reserve));
  }
}

double EnergyModel::moving(double metres, double speed_mps) const {
  if (metres <= 0.0) return 0.0;
  return per_metre * metres + per_second_moving * metres / speed_mps;
}

double EnergyModel::inspection(double length_m, double duration_s, double speed_mps) const {
  const double moving_s = length_m > 0.0 ? length_m / speed_mps : 0.0;
  return moving(length_m, speed_mps) + still(std::max(0.0, duration_s - moving_s));
}

}  // namespace adit::server
