#include "adit/core/adaptive_planner.hpp"

#include "adit/core/frechet.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace adit::core {

void AdaptiveOptions::validate() const {
  if (horizon < 1) {
    throw std::invalid_argument("adaptive horizon must be >= 1 pose, got " +
                                std::to_string(horizon));
  }
  require_finite(deviation_threshold, "adaptive deviation_threshold");
  if (deviation_threshold <= 0.0 || deviation_threshold >= 1.0) {
    throw std::invalid_argument("adaptive deviation_threshold must be in (0, 1), got " +
                                std::to_string(deviation_threshold));
  }
  require_finite(visit_tolerance, "adaptive visit_tolerance");
  if (visit_tolerance <= 0.0) {
    throw std::invalid_argument("adaptive visit_tolerance must be > 0 m, got " +
                                std::to_string(visit_tolerance));
  }
  require_finite(collinear_tolerance, "adaptive collinear_tolerance");
  if (collinear_tolerance < 0.0 || collinear_tolerance >= 1.0) {
    throw std::invalid_argument("adaptive collinear_tolerance must be in [0, 1), got " +
                                std::to_string(collinear_tolerance));
  }
  local.validate();
}

AdaptivePlanner::AdaptivePlanner(PoseSequence tour, CameraModel camera, PlatformLimits platform,
                                 const Vec3& view_direction, AdaptiveOptions options)
    : tour_(std::move(tour)),
      local_(camera, platform, view_direction, options.local),
      options_(options) {
  options_.validate();
  if (tour_.empty()) {
    throw std::invalid_argument("adaptive planner tour must hold at least one view pose, got none");
  }
  for (std::size_t i = 0; i < tour_.size(); ++i) {
    require_finite(tour_[i].position, "tour pose " + std::to_string(i));
    require_finite(tour_[i].yaw, "tour yaw " + std::to_string(i));
  }
  visited_.assign(tour_.size(), false);
}

TickResult AdaptivePlanner::tick(const ViewPose& robot, double feet_z,
                                 const NearestPointQuery& cloud) {
  require_finite(robot.position, "robot position");
  require_finite(robot.yaw, "robot yaw");
  TickResult out;

  // Progress (§5.6): a tour pose is visited when the robot is within tolerance of it or of its
  // aligned counterpart in the segment it was tracking.
  const double tol = options_.visit_tolerance;
  const auto visit = [&](std::size_t j) {
    if (!visited_[j]) {
      visited_[j] = true;
      out.newly_visited.push_back(j);
    }
  };
  for (std::size_t j = progress_; j < tour_.size(); ++j) {
    if ((tour_[j].position - robot.position).norm() <= tol) visit(j);
  }
  for (std::size_t k = 0; k < last_indices_.size(); ++k) {
    if ((last_aligned_[k].position - robot.position).norm() <= tol) visit(last_indices_[k]);
  }
  while (progress_ < tour_.size() && visited_[progress_]) ++progress_;
  out.views_visited = static_cast<std::size_t>(std::count(visited_.begin(), visited_.end(), true));
  out.complete = complete();
  out.mode = mode_;
  if (out.complete) {
    last_indices_.clear();
    last_aligned_.clear();
    return out;
  }

  // Pi_GVP (§5.1): the next N unvisited tour poses.
  const auto horizon = static_cast<std::size_t>(options_.horizon);
  for (std::size_t j = progress_; j < tour_.size() && out.segment_indices.size() < horizon; ++j) {
    if (visited_[j]) continue;
    out.segment_indices.push_back(j);
    out.global_segment.push_back(tour_[j]);
  }

  // Pi_LVP (§5.2), scored on the common length (§5.3-5.4).
  const LocalPrediction prediction = local_.predict(robot, out.global_segment, feet_z, cloud);
  out.local_path = prediction.poses();
  if (!prediction.steps.empty()) out.viewing_distance = prediction.steps.front().range;
  const std::size_t common = out.local_path.size();
  if (common >= 2) {
    Path global = positions(out.global_segment);
    global.resize(common);
    const Path local = positions(out.local_path);
    out.frechet = discrete_frechet(global, local);
    out.gamma_s = deviation_score(out.frechet);
    const AlignmentMode mode = local_.platform().kind == PlatformKind::kGround
                                   ? AlignmentMode::kYawOnly
                                   : AlignmentMode::kRigid3d;
    const Alignment alignment = align_paths(global, local, mode, options_.collinear_tolerance);
    out.rmse_before = alignment.rmse_before;
    out.rmse_after = alignment.rmse_after;
    out.alignment_kind = alignment.kind;
    mode_ = out.gamma_s > options_.deviation_threshold ? TrackingMode::kAdaptive
                                                       : TrackingMode::kGlobal;
    last_transform_ = mode_ == TrackingMode::kAdaptive ? alignment.transform : RigidTransform{};
  } else {
    out.prediction_too_short = true;  // mode and transform stay as they were (§5.2)
  }
  out.mode = mode_;

  // hat Pi_GVP (§5.5) and the path to track.
  const double dyaw = last_transform_.yaw();
  for (const ViewPose& g : out.global_segment) {
    out.aligned_segment.push_back(
        ViewPose{last_transform_.apply(g.position), wrap_angle(g.yaw + dyaw)});
  }
  out.path =
      (mode_ == TrackingMode::kAdaptive && common >= 2) ? out.local_path : out.aligned_segment;
  last_indices_ = out.segment_indices;
  last_aligned_ = out.aligned_segment;
  return out;
}

}  // namespace adit::core
