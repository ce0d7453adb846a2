#include "adit/agent/robot_backend.hpp"

#include <stdexcept>
#include <string>

namespace adit::agent {

Eigen::Vector3d CameraIntrinsics::ray(double u, double v) const {
  return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0).normalized();
}

float DepthImage::at(int u, int v) const {
  if (u < 0 || v < 0 || u >= intrinsics.width || v >= intrinsics.height) {
    throw std::out_of_range("pixel (" + std::to_string(u) + ", " + std::to_string(v) +
                            ") outside the " + std::to_string(intrinsics.width) + " x " +
                            std::to_string(intrinsics.height) + " depth image");
  }
  return depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) +
               static_cast<std::size_t>(u)];
}

std::optional<core::Vec3> DepthImage::point(int u, int v) const {
  const float z = at(u, v);
  if (!(z > 0.0f)) return std::nullopt;
  const Eigen::Vector3d optical((u - intrinsics.cx) / intrinsics.fx * z,
                                (v - intrinsics.cy) / intrinsics.fy * z, z);
  return world_from_camera * optical;
}

}  // namespace adit::agent
