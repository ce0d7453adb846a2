#pragma once

// Helpers shared by the core tests and benchmarks: error-message checks and synthetic scenes.

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::core::test {

using adit::test::expect_invalid;

/// Points of the vertical wall y = `wall_y`, x in [x0, x1], z in [0, height], on a grid of
/// `spacing` (grid nodes at integer multiples of `spacing`), plus, when `floor_depth` > 0, the
/// floor z = 0 in front of it (y in [wall_y - floor_depth, wall_y)).
inline std::vector<Vec3> wall_scene(double wall_y, double x0, double x1, double height,
                                    double spacing, double floor_depth = 0.0) {
  std::vector<Vec3> pts;
  const auto range = [spacing](double a, double b) {
    std::vector<double> out;
    for (auto i = static_cast<long>(std::ceil(a / spacing - 1e-9));
         static_cast<double>(i) * spacing <= b + 1e-9; ++i) {
      out.push_back(static_cast<double>(i) * spacing);
    }
    return out;
  };
  for (const double x : range(x0, x1)) {
    for (const double z : range(0.0, height)) pts.emplace_back(x, wall_y, z);
    if (floor_depth > 0.0) {
      for (const double d : range(spacing, floor_depth)) pts.emplace_back(x, wall_y - d, 0.0);
    }
  }
  return pts;
}

/// Grid spacing along u of the paper's camera at d_view = 2 m: W (1 - gamma_H), m.
inline double paper_spacing_u() {
  const CameraModel camera;
  return camera.footprint_width(camera.d_view()) * (1.0 - camera.gamma_h());
}

/// View poses 2 m in front of the wall y = 0 facing it, camera at height `z`:
/// x = k * paper_spacing_u() for k = first .. first + count - 1.
inline PoseSequence wall_poses(int first, int count, double z) {
  PoseSequence out;
  for (int k = first; k < first + count; ++k) {
    out.push_back({Vec3(k * paper_spacing_u(), -2.0, z), std::numbers::pi / 2});
  }
  return out;
}

}  // namespace adit::core::test
