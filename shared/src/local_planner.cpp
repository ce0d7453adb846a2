#include "adit/core/local_planner.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace adit::core {

void LocalPlannerOptions::validate() const {
  require_finite(max_range, "local planner max_range");
  if (max_range <= 0.0) {
    throw std::invalid_argument("local planner max_range must be > 0 m, got " +
                                std::to_string(max_range));
  }
  require_finite(ground_margin, "local planner ground_margin");
  if (ground_margin < 0.0) {
    throw std::invalid_argument("local planner ground_margin must be >= 0 m, got " +
                                std::to_string(ground_margin));
  }
  require_finite(vertical_tolerance, "local planner vertical_tolerance");
  if (vertical_tolerance <= 0.0 || vertical_tolerance >= std::numbers::pi / 2.0) {
    throw std::invalid_argument("local planner vertical_tolerance must be in (0, pi/2) rad, got " +
                                std::to_string(vertical_tolerance));
  }
}

PoseSequence LocalPrediction::poses() const {
  PoseSequence out;
  out.reserve(steps.size());
  for (const auto& s : steps) out.push_back(s.pose);
  return out;
}

LocalViewPlanner::LocalViewPlanner(CameraModel camera, PlatformLimits platform,
                                   const Vec3& view_direction, LocalPlannerOptions options)
    : camera_(camera), platform_(platform), options_(options) {
  platform_.validate();
  options_.validate();
  require_finite(view_direction, "local planner view_direction");
  if (view_direction.norm() <= 0.0) {
    throw std::invalid_argument("local planner view_direction must be a non-zero vector");
  }
  view_direction_ = view_direction.normalized();
}

std::optional<LocalStep> LocalViewPlanner::step(const ViewPose& from, const Vec3& guide,
                                                double guide_yaw, double feet_z,
                                                const NearestPointQuery& cloud) const {
  require_finite(from.position, "local step pose position");
  require_finite(from.yaw, "local step pose yaw");
  require_finite(guide, "local step guide");
  require_finite(guide_yaw, "local step guide_yaw");
  const bool ground = platform_.kind == PlatformKind::kGround;
  if (ground) require_finite(feet_z, "local step feet_z");
  PointFilter filter;
  filter.direction = view_direction_;
  filter.cone_half_angle = camera_.alpha() / 2.0;
  filter.max_range = options_.max_range;
  filter.min_z =
      ground ? feet_z + options_.ground_margin : -std::numeric_limits<double>::infinity();
  const auto nn = cloud.nearest(from.position, filter);
  constexpr double kMinRange = 1e-9;
  if (!nn || nn->distance < kMinRange) return std::nullopt;

  const double r = nn->distance;
  const Vec3 nu_x = (nn->point - from.position) / r;
  const bool vertical = std::abs(nu_x.z()) > std::cos(options_.vertical_tolerance);
  const Vec3 side_ref = vertical ? Vec3(std::cos(guide_yaw), std::sin(guide_yaw), 0.0).cross(nu_x)
                                 : Vec3::UnitZ().cross(nu_x);
  const Vec3 nu_y = side_ref.normalized();
  const Vec3 nu_z = nu_x.cross(nu_y);

  const double d_view = camera_.d_view();
  const double d_insp = r - d_view;
  const double d_hov = camera_.footprint_width(r) * (1.0 - camera_.gamma_h());
  const double d_vov = camera_.footprint_height(r) * (1.0 - camera_.gamma_v());
  // The global step seen from distance r: scaled with the footprint, bounded by Eq. 1.
  const double s_y = std::clamp(guide.dot(nu_y) * r / d_view, -d_hov, d_hov);
  const double s_z = ground ? 0.0 : std::clamp(guide.dot(nu_z) * r / d_view, -d_vov, d_vov);

  LocalStep out;
  out.surface_point = nn->point;
  out.range = r;
  out.pose.position = from.position + nu_x * d_insp + nu_y * s_y + nu_z * s_z;
  if (ground) out.pose.position.z() = from.position.z();  // a ground robot keeps its camera height
  out.pose.yaw = vertical ? wrap_angle(guide_yaw) : std::atan2(nu_x.y(), nu_x.x());
  return out;
}

LocalPrediction LocalViewPlanner::predict(const ViewPose& robot, const PoseSequence& global_segment,
                                          double feet_z, const NearestPointQuery& cloud) const {
  if (global_segment.empty()) {
    throw std::invalid_argument("local prediction needs a non-empty global segment (horizon >= 1)");
  }
  for (std::size_t i = 0; i < global_segment.size(); ++i) {
    require_finite(global_segment[i].position, "global segment pose " + std::to_string(i));
    require_finite(global_segment[i].yaw, "global segment yaw " + std::to_string(i));
  }
  LocalPrediction out;
  out.steps.reserve(global_segment.size());
  ViewPose x = robot;
  for (std::size_t i = 0; i < global_segment.size(); ++i) {
    const Vec3& prev = i == 0 ? robot.position : global_segment[i - 1].position;
    const auto s = step(x, global_segment[i].position - prev, global_segment[i].yaw, feet_z, cloud);
    if (!s) break;
    out.steps.push_back(*s);
    x = s->pose;
  }
  return out;
}

}  // namespace adit::core
