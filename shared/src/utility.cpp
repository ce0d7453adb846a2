#include "adit/core/utility.hpp"

#include "adit/core/geometry.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

// Derivative of depth along one image axis by central differences, one-sided at a missing
// neighbour; nullopt when both neighbours are missing.
std::optional<double> gradient(double before, double after, double centre) {
  const bool has_before = !std::isnan(before);
  const bool has_after = !std::isnan(after);
  if (has_before && has_after) return 0.5 * (after - before);
  if (has_after) return after - centre;
  if (has_before) return centre - before;
  return std::nullopt;
}

}  // namespace

void DepthImage::validate() const {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("depth image width and height must be > 0, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  const auto expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (depth.size() != expected) {
    throw std::invalid_argument(
        "depth image depth must hold width * height = " + std::to_string(expected) +
        " values, got " + std::to_string(depth.size()));
  }
  require_finite(fx, "depth image fx");
  require_finite(fy, "depth image fy");
  require_finite(cx, "depth image cx");
  require_finite(cy, "depth image cy");
  if (fx <= 0.0 || fy <= 0.0) {
    throw std::invalid_argument("depth image focal lengths fx, fy must be > 0 pixels");
  }
}

ViewpointUtility viewpoint_utility(const DepthImage& image, double max_range) {
  image.validate();
  require_finite(max_range, "utility max_range");
  if (max_range <= 0.0) {
    throw std::invalid_argument("utility max_range must be > 0 m, got " +
                                std::to_string(max_range));
  }
  const int w = image.width;
  const int h = image.height;
  constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
  // Depth with every invalid sample replaced by NaN (and NaN outside the image).
  const auto at = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= w || v >= h) return kMissing;
    const double z = image.depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                                 static_cast<std::size_t>(u)];
    return (std::isfinite(z) && z > 0.0 && z <= max_range) ? z : kMissing;
  };
  double sum = 0.0;
  std::size_t valid = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double z = at(u, v);
      if (std::isnan(z)) continue;
      const auto zu = gradient(at(u - 1, v), at(u + 1, v), z);
      const auto zv = gradient(at(u, v - 1), at(u, v + 1), z);
      if (!zu || !zv) continue;
      // P(u, v) = Z ray(u, v); the normal is dP/du x dP/dv (Nakagawa et al. 2015).
      const Vec3 ray((u - image.cx) / image.fx, (v - image.cy) / image.fy, 1.0);
      const Vec3 dpdu = *zu * ray + Vec3(z / image.fx, 0.0, 0.0);
      const Vec3 dpdv = *zv * ray + Vec3(0.0, z / image.fy, 0.0);
      const Vec3 normal = dpdu.cross(dpdv);
      const double norm = normal.norm();
      if (norm <= 0.0) continue;
      sum += std::abs(normal.dot(ray)) / (norm * ray.norm());
      ++valid;
    }
  }
  return {valid > 0 ? sum / static_cast<double>(valid) : std::numeric_limits<double>::quiet_NaN(),
          valid};
}

}  // namespace adit::core
