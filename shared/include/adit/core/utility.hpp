#pragma once

#include <cstddef>
#include <vector>

namespace adit::core {

/// A depth image from a pinhole camera: row-major depth along the optical axis (m), 0 or NaN
/// where the sensor has no return. Camera frame: x right, y down, z forward.
struct DepthImage {
  int width{0};
  int height{0};
  std::vector<float> depth;  ///< width * height values, row-major
  double fx{0.0};            ///< focal length, pixels
  double fy{0.0};
  double cx{0.0};  ///< principal point, pixels
  double cy{0.0};

  /// Throws std::invalid_argument naming the bad field (non-positive size or focal length,
  /// depth count not width * height, non-finite intrinsics).
  void validate() const;
};

/// Viewpoint utility of one image (METHOD.md §6).
struct ViewpointUtility {
  double utility{0.0};          ///< mean cos(incidence) over valid pixels, [0, 1]; NaN if none
  std::size_t valid_pixels{0};  ///< pixels with a valid depth and a valid normal
};

/// Per-pixel normals from depth gradients (Nakagawa et al. 2015) and the mean `|cos|` of the
/// angle between each normal and its viewing ray. Pixels with depth 0, NaN, inf or beyond
/// `max_range` (m), or without a valid neighbour in each image direction, are ignored. Throws
/// std::invalid_argument on an invalid image or a non-positive range. Pure; thread-safe.
[[nodiscard]] ViewpointUtility viewpoint_utility(const DepthImage& image, double max_range);

}  // namespace adit::core
