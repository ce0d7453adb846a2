#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/platform.hpp"
#include "adit/core/polygon.hpp"

#include <functional>
#include <vector>

namespace adit::core {

/// Options of the global view planner (METHOD.md §1).
struct ViewPlanOptions {
  /// Optional map query: true when a world point (m) is free space for the robot. Orients the
  /// surface normal toward free space and moves poses out of collision; empty: the vertex order
  /// orients the normal and no pose is moved. Called from the planning thread only.
  std::function<bool(const Vec3&)> is_free;
  /// Floor height (m) under the ROI; a ground robot's camera stays within
  /// `[floor_z + camera_z_min, floor_z + camera_z_max]`.
  double floor_z{0.0};
};

/// How the plan's surface normal was oriented.
enum class NormalSource { kFreeSpace, kVertexOrder };

/// One pose of a global view plan. Grid points whose poses clamping (or moving) made coincide
/// share one view: the first in plan order keeps `target`, the others are in `merged`.
struct PlannedView {
  ViewPose pose;
  Vec3 target{Vec3::Zero()};  ///< grid point on the surface this pose looks at, m
  std::vector<Vec3> merged;   ///< further grid points this pose stands for, in grid order, m
  bool clamped{false};        ///< moved into the ground robot's camera height range
  bool moved{false};          ///< moved out of collision (METHOD.md §1.7)
  /// Share of the intended footprints (W x H at d_view) of `target` and `merged` that the pose
  /// no longer covers, their mean, [0, 1]; 0 unless clamped or moved.
  double lost_coverage{0.0};
};

/// The global view plan `Z` of one ROI.
struct GlobalViewPlan {
  std::vector<PlannedView> views;  ///< rows along w (bottom first), serpentine along u
  std::vector<Vec3> dropped;       ///< grid targets whose pose could not be made free
  Vec3 normal{Vec3::UnitZ()};      ///< unit surface normal, pointing toward the cameras
  Vec3 axis_u{Vec3::UnitX()};      ///< in-plane horizontal axis
  Vec3 axis_w{Vec3::UnitY()};      ///< in-plane axis `normal x axis_u`
  double spacing_u{0.0};           ///< grid spacing along u, m: W (1 - gamma_H)
  double spacing_w{0.0};           ///< grid spacing along w, m: H (1 - gamma_V)
  NormalSource normal_source{NormalSource::kVertexOrder};
  std::size_t clamped_count{0};  ///< grid points whose pose was clamped (merged ones included)
  std::size_t merged_count{0};   ///< grid points merged into an earlier view (sum of `merged`)
  /// Mean lost coverage over every grid point with a pose (merged ones included), [0, 1].
  double lost_coverage{0.0};

  /// The poses in plan order.
  [[nodiscard]] PoseSequence poses() const;
};

/// Poses of a plan closer than this are one view (merged), m.
inline constexpr double kSamePoseM = 1e-3;

/// Plans the view poses of `roi` (METHOD.md §1): Newell normal oriented to free space, overlap
/// grid centred on the bounding box, even-odd in-polygon filter, poses at `d_view` facing the
/// surface, ground-robot clamping; poses that coincide after clamping or moving (within
/// kSamePoseM) are merged into the first. Throws std::invalid_argument naming an invalid platform
/// field, a non-finite `floor_z`, or a grid of more than 10^7 points over the ROI's bounding
/// box (a tiny d_view or an overlap near 1). Pure function; thread-safe if `is_free` is.
[[nodiscard]] GlobalViewPlan plan_global_views(const Polygon& roi, const CameraModel& camera,
                                               const PlatformLimits& platform,
                                               const ViewPlanOptions& options = {});

/// Unit direction from the cameras toward the ROI plane: the polygon normal signed so that it
/// points from the side holding `plan`'s poses into the surface (an agent's view axis from an
/// assignment). Throws std::invalid_argument when `plan` is empty or not finite.
[[nodiscard]] Vec3 viewing_direction(const Polygon& roi, const PoseSequence& plan);

}  // namespace adit::core
