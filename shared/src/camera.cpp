#include "adit/core/camera.hpp"

#include "adit/core/geometry.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

void require_fov(double deg, const char* field) {
  require_finite(deg, field);
  if (deg <= 0.0 || deg >= 180.0) {
    throw std::invalid_argument(std::string(field) + " must be in (0, 180) degrees, got " +
                                std::to_string(deg));
  }
}

void require_overlap(double v, const char* field) {
  require_finite(v, field);
  if (v < 0.0 || v >= 1.0) {
    throw std::invalid_argument(std::string(field) + " must be in [0, 1), got " +
                                std::to_string(v));
  }
}

}  // namespace

CameraModel::CameraModel(double alpha_deg, double beta_deg, double d_view_m, double gamma_h,
                         double gamma_v) {
  require_fov(alpha_deg, "camera alpha (horizontal FOV)");
  require_fov(beta_deg, "camera beta (vertical FOV)");
  require_finite(d_view_m, "camera d_view");
  if (d_view_m <= 0.0) {
    throw std::invalid_argument("camera d_view must be > 0 m, got " + std::to_string(d_view_m));
  }
  require_overlap(gamma_h, "camera gamma_H (horizontal overlap)");
  require_overlap(gamma_v, "camera gamma_V (vertical overlap)");
  alpha_ = alpha_deg * kDegToRad;
  beta_ = beta_deg * kDegToRad;
  d_view_ = d_view_m;
  gamma_h_ = gamma_h;
  gamma_v_ = gamma_v;
}

double CameraModel::alpha_deg() const { return alpha_ / kDegToRad; }
double CameraModel::beta_deg() const { return beta_ / kDegToRad; }
double CameraModel::footprint_width(double r) const { return 2.0 * r * std::tan(alpha_ / 2.0); }
double CameraModel::footprint_height(double r) const { return 2.0 * r * std::tan(beta_ / 2.0); }

}  // namespace adit::core
