#pragma once

#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/nearest_point.hpp"
#include "adit/core/platform.hpp"

#include <optional>
#include <vector>

namespace adit::core {

/// Options of the local view planner (METHOD.md §5.2).
struct LocalPlannerOptions {
  double max_range{8.0};  ///< sensor range for the nearest surface point, m, > 0
  /// Ground robots ignore points lower than `feet_z + ground_margin`, m, >= 0.
  double ground_margin{0.15};
  /// `nu_x` closer than this to vertical (rad) builds `nu_y` from the global heading, (0, pi/2).
  double vertical_tolerance{0.087};

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One predicted local pose and the surface point it was derived from.
struct LocalStep {
  ViewPose pose;                     ///< X_{i+1}
  Vec3 surface_point{Vec3::Zero()};  ///< p_nn seen from X_i
  double range{0.0};                 ///< r = |p_nn - X_i|, m
};

/// The N-step local prediction `Pi_LVP`; shorter than the global segment when the surface
/// leaves the sensor's range (empty when no surface is in view from the robot).
struct LocalPrediction {
  std::vector<LocalStep> steps;

  /// The predicted poses, in order.
  [[nodiscard]] PoseSequence poses() const;
};

/// The local view planner of the paper (Eq. 1-2) guided by the global plan (METHOD.md §5.2).
/// Immutable; `step` and `predict` may be called concurrently.
class LocalViewPlanner {
 public:
  /// `view_direction`: toward the ROI (e.g. core::viewing_direction), the axis of the view cone
  /// the camera's horizontal half-FOV wide. Throws std::invalid_argument naming an invalid
  /// platform field, option or a zero / non-finite direction.
  LocalViewPlanner(CameraModel camera, PlatformLimits platform, const Vec3& view_direction,
                   LocalPlannerOptions options = {});

  /// One step from `from` (Eq. 1 with steps signed by the global step `guide`, m, and heading
  /// `guide_yaw`, rad, used for a vertical `nu_x`); nullopt when no surface point is in view.
  /// `feet_z` (m) is the ground under a ground robot (ignored for aerial ones). Throws
  /// std::invalid_argument on non-finite input.
  [[nodiscard]] std::optional<LocalStep> step(const ViewPose& from, const Vec3& guide,
                                              double guide_yaw, double feet_z,
                                              const NearestPointQuery& cloud) const;

  /// N-step prediction from `robot` guided by `global_segment` (`Pi_GVP`, N = its size); stops
  /// early when no surface is in view. Throws std::invalid_argument on an empty segment or
  /// non-finite input.
  [[nodiscard]] LocalPrediction predict(const ViewPose& robot, const PoseSequence& global_segment,
                                        double feet_z, const NearestPointQuery& cloud) const;

  [[nodiscard]] const CameraModel& camera() const { return camera_; }
  [[nodiscard]] const PlatformLimits& platform() const { return platform_; }

 private:
  CameraModel camera_;
  PlatformLimits platform_;
  Vec3 view_direction_;
  LocalPlannerOptions options_;
};

}  // namespace adit::core
