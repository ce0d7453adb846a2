#include "adit/agent/robot_backend.hpp"

#include <stdexcept>
#include <string>

namespace adit::agent {

Eigen::Vector3d CameraIntrinsics::ray(double u, double v) const {
  return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0).normalized();
}

core::DepthImage DepthImage::to_core() const {
  core::DepthImage out;
  out.width = intrinsics.width;
  out.height = intrinsics.height;
  out.depth = depth;
  out.fx = intrinsics.fx;
  out.fy = intrinsics.fy;
  out.cx = intrinsics.cx;
  out.cy = intrinsics.cy;
  return out;
}

float DepthImage::at(int u, int v) const {
  if (u < 0 || v < 0 || u >= intrinsics.width || v >= intrinsics.height) {
    throw std::out_of_range("pixel (" + std::to_string(u) + ", " + std::to_string(v) +
                            ") outside the " + std::to_string(intrinsics.width) + " x " +
                            std::to_string(intrinsics.height) + " depth image");
  }
  const std::size_t index =
      static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) +
      static_cast<std::size_t>(u);
  if (index >= depth.size()) {  // a backend filled fewer than width x height values
    throw std::out_of_range("depth image holds " + std::to_string(depth.size()) +
                            " values, fewer than its " + std::to_string(intrinsics.width) + " x " +
                            std::to_string(intrinsics.height) + " pixels");
  }
  return depth[index];
}

std::optional<core::Vec3> DepthImage::point(int u, int v) const {
  const float z = at(u, v);
  if (!(z > 0.0f)) return std::nullopt;
  const Eigen::Vector3d optical((u - intrinsics.cx) / intrinsics.fx * z,
                                (v - intrinsics.cy) / intrinsics.fy * z, z);
  return world_from_camera * optical;
}

}  // namespace adit::agent
