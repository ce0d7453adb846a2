#include "adit/sim/inspection_truth.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::sim {

core::InspectionQuality true_inspection_quality(const RayCaster& world, const core::Polygon& roi,
                                                const core::CameraModel& camera,
                                                const agent::CameraIntrinsics& intrinsics,
                                                std::span<const core::ViewQuality> views,
                                                const core::CoverageSpec& spec) {
  const agent::CameraIntrinsics& k = intrinsics;
  if (k.width < 1 || k.height < 1 || !(k.fx > 0.0) || !(k.fy > 0.0) || !(k.max_range > 0.0)) {
    throw std::invalid_argument(
        "true_inspection_quality: intrinsics need width, height, fx, fy and max_range > 0 "
        "(got " +
        std::to_string(k.width) + " x " + std::to_string(k.height) + ", fx " +
        std::to_string(k.fx) + ", fy " + std::to_string(k.fy) + ", max_range " +
        std::to_string(k.max_range) + ")");
  }
  core::InspectionQuality truth(roi, camera, spec);
  std::vector<core::SurfaceSample> samples;
  for (const core::ViewQuality& view : views) {
    samples.clear();
    const Eigen::Isometry3d& pose = view.world_from_camera;
    // The pixels the estimate uses: those with neighbours for a normal.
    constexpr int kBorder = core::kCoverageNormalSpan;
    for (int v = kBorder; v < k.height - kBorder; ++v) {
      for (int u = kBorder; u < k.width - kBorder; ++u) {
        const core::Vec3 optical = k.ray(u, v);
        const core::Vec3 direction = pose.linear() * optical;
        const auto hit = world.hit(pose.translation(), direction, k.max_range);
        if (!hit || hit->distance < k.min_range) continue;
        core::SurfaceSample s;
        s.point = pose.translation() + hit->distance * direction;
        s.depth = hit->distance * optical.z();
        s.cos_off_axis = optical.z();
        s.cos_incidence = std::abs(hit->normal.dot(direction));
        samples.push_back(s);
      }
    }
    (void)truth.add_samples(samples, std::sqrt(k.fx * k.fy), pose, view.stamp_s);
  }
  return truth;
}

}  // namespace adit::sim
