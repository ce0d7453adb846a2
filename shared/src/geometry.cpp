#include "adit/core/geometry.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::core {

Vec3 ViewPose::heading() const { return {std::cos(yaw), std::sin(yaw), 0.0}; }

void require_finite(double v, std::string_view field) {
  if (!std::isfinite(v)) {
    throw std::invalid_argument(std::string(field) + " must be a finite number, got " +
                                std::to_string(v));
  }
}

void require_finite(const Vec3& v, std::string_view field) {
  if (!v.allFinite()) {
    throw std::invalid_argument(std::string(field) +
                                " must have finite coordinates (no NaN or infinity)");
  }
}

void require_valid_path(const Path& path, std::string_view field) {
  if (path.empty()) {
    throw std::invalid_argument(std::string(field) + " must hold at least one point, got none");
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    require_finite(path[i], std::string(field) + "[" + std::to_string(i) + "]");
  }
}

Path positions(const PoseSequence& poses) {
  Path out;
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back(p.position);
  return out;
}

double path_length(const Path& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  return total;
}

double wrap_angle(double rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double a = std::fmod(rad + std::numbers::pi, two_pi);
  if (a <= 0.0) a += two_pi;
  return a - std::numbers::pi;
}

}  // namespace adit::core
