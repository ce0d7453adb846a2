#pragma once

#include "adit/core/alignment.hpp"
#include "adit/core/camera.hpp"
#include "adit/core/geometry.hpp"
#include "adit/core/local_planner.hpp"
#include "adit/core/mission.hpp"
#include "adit/core/nearest_point.hpp"
#include "adit/core/platform.hpp"

#include <cstddef>
#include <optional>
#include <vector>

namespace adit::core {

/// Options of the adaptive loop (METHOD.md §5).
struct AdaptiveOptions {
  int horizon{8};                   ///< N, poses of Pi_GVP and Pi_LVP, >= 1
  double deviation_threshold{0.5};  ///< Gamma_t, in (0, 1)
  double visit_tolerance{0.3};      ///< a tour pose is visited within this distance, m, > 0
  double collinear_tolerance{kCollinearTolerance};  ///< alignment guard, [0, 1)
  LocalPlannerOptions local;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// The decision of one planning tick.
struct TickResult {
  TrackingMode mode{TrackingMode::kGlobal};  ///< which path to track
  /// Path to track: Pi_LVP in adaptive mode; hat Pi_GVP otherwise (= Pi_GVP in global mode, the
  /// last alignment applied when adaptive mode holds over a too-short prediction); empty when
  /// complete.
  PoseSequence path;
  PoseSequence global_segment;               ///< Pi_GVP: the next N unvisited tour poses
  PoseSequence local_path;                   ///< Pi_LVP (may be shorter than N, or empty)
  PoseSequence aligned_segment;              ///< hat Pi_GVP
  std::vector<std::size_t> segment_indices;  ///< tour index of each pose of Pi_GVP
  double frechet{0.0};      ///< F_D on the common length, m (0 when it is under 2 poses)
  double gamma_s{0.0};      ///< deviation score, [0, 1)
  double rmse_before{0.0};  ///< Pi_GVP vs Pi_LVP before alignment, m
  double rmse_after{0.0};   ///< after alignment, m
  AlignmentKind alignment_kind{AlignmentKind::kTranslationOnly};
  bool prediction_too_short{false};        ///< Pi_LVP under 2 poses: mode left unchanged
  std::optional<double> viewing_distance;  ///< r at the robot, m; nullopt: no surface
  std::vector<std::size_t> newly_visited;  ///< tour indices visited at this tick
  std::size_t views_visited{0};            ///< visited so far (including now)
  bool complete{false};                    ///< every tour pose visited
};

/// The per-tick adaptive decision of METHOD.md §5.3-5.6 over one task's tour `Z*`.
///
/// Holds the tour, the visited set and the last alignment. Not thread-safe: one owner calls
/// `tick` (the agent's planning loop).
class AdaptivePlanner {
 public:
  /// `tour`: `Z*` in visiting order; `view_direction`: toward the ROI (core::viewing_direction).
  /// Throws std::invalid_argument naming an empty or non-finite tour, an invalid option,
  /// platform field or direction.
  AdaptivePlanner(PoseSequence tour, CameraModel camera, PlatformLimits platform,
                  const Vec3& view_direction, AdaptiveOptions options = {});

  /// One tick: marks tour poses within tolerance of the robot (directly or through the last
  /// aligned segment) visited, predicts Pi_LVP from `robot` over `cloud`, scores it against
  /// Pi_GVP and picks the path to track. `feet_z`: ground height under a ground robot, m
  /// (ignored for aerial ones). Throws std::invalid_argument on a non-finite pose.
  [[nodiscard]] TickResult tick(const ViewPose& robot, double feet_z,
                                const NearestPointQuery& cloud);

  [[nodiscard]] const PoseSequence& tour() const { return tour_; }
  /// Visited flag of each tour pose.
  [[nodiscard]] const std::vector<bool>& visited() const { return visited_; }
  /// Index of the first unvisited tour pose (tour size when complete).
  [[nodiscard]] std::size_t progress() const { return progress_; }
  /// Mode chosen at the last tick (kGlobal before the first).
  [[nodiscard]] TrackingMode mode() const { return mode_; }
  [[nodiscard]] bool complete() const { return progress_ == tour_.size(); }

 private:
  PoseSequence tour_;
  LocalViewPlanner local_;
  AdaptiveOptions options_;
  std::vector<bool> visited_;
  std::size_t progress_{0};
  TrackingMode mode_{TrackingMode::kGlobal};
  RigidTransform last_transform_;
  std::vector<std::size_t> last_indices_;
  PoseSequence last_aligned_;
};

}  // namespace adit::core
