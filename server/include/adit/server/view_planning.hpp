#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/polygon.hpp"

namespace adit::mapping {
class OccupancyMap;
}

// The server's part of Algorithm 1 (METHOD.md §1): GenerateGlobalViewPlan over the historical
// map M_H.

namespace adit::server {

/// The limits the server plans with for a platform kind: core::PlatformLimits::quadruped()
/// for ground, core::PlatformLimits::aerial() for aerial.
[[nodiscard]] core::PlatformLimits reference_limits(core::PlatformKind kind);

/// The global view poses of an ROI for one platform over M_H, in plan order; empty when the
/// ROI got no view pose. The ROI's free side and the floor under it come from `historical`.
/// Throws std::invalid_argument for an invalid platform. Thread-safe (reads `historical`).
[[nodiscard]] core::PoseSequence plan_view_poses(const mapping::OccupancyMap& historical,
                                                 const core::Polygon& roi,
                                                 const core::CameraModel& camera,
                                                 const core::PlatformLimits& platform);

/// The global view plan of an ROI for one platform over M_H, as an assignment (roi, camera and
/// view plan set; ids, robot, map and epoch left to the caller). Throws std::invalid_argument
/// for an invalid platform, or when the plan has no pose.
[[nodiscard]] core::Assignment plan_assignment(const mapping::OccupancyMap& historical,
                                               const core::Polygon& roi,
                                               const core::CameraModel& camera,
                                               const core::PlatformLimits& platform);

}  // namespace adit::server
