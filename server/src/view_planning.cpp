#include "adit/server/view_planning.hpp"

#include "adit/core/view_plan.hpp"
#include "adit/mapping/occupancy_map.hpp"

#include <algorithm>
#include <stdexcept>

namespace adit::server {
namespace {

// Height of the floor under `p` in the map: the top of the first occupied voxel below it.
double floor_below(const mapping::OccupancyMap& map, const core::Vec3& p, double fallback) {
  const double step = map.resolution();
  for (double dz = 0.0; dz < 10.0; dz += step) {
    const core::Vec3 q = p - core::Vec3(0, 0, dz);
    if (map.is_occupied(q)) return q.z() + 0.5 * step;
  }
  return fallback;
}

}  // namespace

core::PlatformLimits reference_limits(core::PlatformKind kind) {
  return kind == core::PlatformKind::kAerial ? core::PlatformLimits::aerial()
                                             : core::PlatformLimits::quadruped();
}

core::PoseSequence plan_view_poses(const mapping::OccupancyMap& historical,
                                   const core::Polygon& roi, const core::CameraModel& camera,
                                   const core::PlatformLimits& platform) {
  core::ViewPlanOptions options;
  options.is_free = [&](const core::Vec3& p) { return historical.is_free(p); };
  double lowest = roi.vertices().front().z();
  for (const auto& v : roi.vertices()) lowest = std::min(lowest, v.z());
  // The floor in front of the ROI, on its free side (either side of the polygon is tried).
  const core::Vec3 front = roi.centroid() + roi.normal() * camera.d_view();
  const core::Vec3 back = roi.centroid() - roi.normal() * camera.d_view();
  options.floor_z = floor_below(historical, historical.is_free(front) ? front : back, lowest);
  return core::plan_global_views(roi, camera, platform, options).poses();
}

core::Assignment plan_assignment(const mapping::OccupancyMap& historical, const core::Polygon& roi,
                                 const core::CameraModel& camera,
                                 const core::PlatformLimits& platform) {
  core::Assignment a;
  a.view_plan = plan_view_poses(historical, roi, camera, platform);
  if (a.view_plan.empty()) {
    throw std::invalid_argument("plan_assignment: the ROI got no view pose");
  }
  a.roi = roi.vertices();
  a.camera = camera;
  return a;
}

}  // namespace adit::server
