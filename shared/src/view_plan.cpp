#include "adit/core/view_plan.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

using Vec2 = Eigen::Vector2d;

// Most grid points a plan may lay over an ROI's bounding box (a 1 km x 1 km floor at the
// paper's 1.1 m spacing is below it).
constexpr std::size_t kMaxGridPoints = 10'000'000;

// Even-odd point-in-polygon test; points on an edge (within `eps`) count as inside.
bool inside_polygon(const std::vector<Vec2>& poly, const Vec2& p, double eps) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    const Vec2 ab = b - a;
    const double len = ab.norm();
    if (len <= 0.0) continue;  // repeated vertex
    const double t = std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0);
    if ((a + t * ab - p).norm() <= eps) return true;
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * ab.x() / ab.y()) {
      inside = !inside;
    }
  }
  return inside;
}

// Share of the intended footprint (W x H centred on the target, seen from d_view) that a camera
// at `position` looking along -n no longer covers.
double lost_coverage(const Vec3& position, const Vec3& target, const GlobalViewPlan& plan,
                     double width, double height, double d_view) {
  const Vec3 rel = position - target;
  const double r = rel.dot(plan.normal);
  if (r <= 0.0) return 1.0;
  const double scale = r / d_view;
  const auto overlap = [](double centre, double half, double half_ref) {
    return std::max(0.0, std::min(centre + half, half_ref) - std::max(centre - half, -half_ref));
  };
  const double ou = overlap(rel.dot(plan.axis_u), 0.5 * width * scale, 0.5 * width);
  const double ow = overlap(rel.dot(plan.axis_w), 0.5 * height * scale, 0.5 * height);
  return std::clamp(1.0 - (ou * ow) / (width * height), 0.0, 1.0);
}

// Orients the Newell normal toward free space by probing both sides of the centroid.
NormalSource orient_normal(const Polygon& roi, const ViewPlanOptions& options, double d_view,
                           Vec3& normal) {
  normal = roi.normal();
  if (!options.is_free) return NormalSource::kVertexOrder;
  int score = 0;  // > 0: +n side freer
  for (const double k : {0.25, 0.5, 1.0}) {
    score += options.is_free(roi.centroid() + normal * (k * d_view)) ? 1 : 0;
    score -= options.is_free(roi.centroid() - normal * (k * d_view)) ? 1 : 0;
  }
  if (score == 0) return NormalSource::kVertexOrder;
  if (score < 0) normal = -normal;
  return NormalSource::kFreeSpace;
}

// Grid points of the overlap spacing inside the polygon (METHOD.md §1.4), rows along w,
// serpentine along u; the centroid alone when no grid point falls inside.
std::vector<Vec3> grid_targets(const Polygon& roi, const GlobalViewPlan& plan) {
  // Polygon in in-plane coordinates about the centroid.
  const Vec3& origin = roi.centroid();
  std::vector<Vec2> poly;
  poly.reserve(roi.vertices().size());
  Vec2 lo = Vec2::Constant(INFINITY);
  Vec2 hi = Vec2::Constant(-INFINITY);
  for (const auto& v : roi.vertices()) {
    const Vec3 rel = v - origin;
    poly.emplace_back(rel.dot(plan.axis_u), rel.dot(plan.axis_w));
    lo = lo.cwiseMin(poly.back());
    hi = hi.cwiseMax(poly.back());
  }
  const double extent = (hi - lo).norm();
  const double eps = 1e-9 * std::max(1.0, extent);
  // Grid lines centred on the bounding box: as many whole spacings as fit, equal margins.
  const auto count = [eps](double a, double b, double spacing) {
    return std::floor((b - a) / spacing + eps) + 1.0;
  };
  const double count_u = count(lo.x(), hi.x(), plan.spacing_u);
  const double count_w = count(lo.y(), hi.y(), plan.spacing_w);
  if (!(count_u * count_w <= static_cast<double>(kMaxGridPoints))) {  // also catches inf
    throw std::invalid_argument(
        "view plan grid of " + std::to_string(count_u) + " x " + std::to_string(count_w) +
        " points exceeds the limit of " + std::to_string(kMaxGridPoints) +
        "; the ROI is too large for the camera's grid spacing (d_view, FOV, overlaps)");
  }
  const auto lines = [](double a, double b, double spacing, double n) {
    const auto count = static_cast<std::size_t>(n);
    std::vector<double> out(count);
    const double centre = 0.5 * (a + b);
    for (std::size_t i = 0; i < count; ++i) {
      out[i] = centre + (static_cast<double>(i) - 0.5 * static_cast<double>(count - 1)) * spacing;
    }
    return out;
  };
  const std::vector<double> us = lines(lo.x(), hi.x(), plan.spacing_u, count_u);
  const std::vector<double> ws = lines(lo.y(), hi.y(), plan.spacing_w, count_w);
  std::vector<Vec3> targets;
  for (std::size_t row = 0; row < ws.size(); ++row) {
    for (std::size_t k = 0; k < us.size(); ++k) {
      const std::size_t col = row % 2 == 0 ? k : us.size() - 1 - k;  // serpentine
      const Vec2 g(us[col], ws[row]);
      if (inside_polygon(poly, g, eps)) {
        targets.push_back(origin + plan.axis_u * g.x() + plan.axis_w * g.y());
      }
    }
  }
  if (targets.empty()) targets.push_back(origin);  // smaller than one grid cell
  return targets;
}

// Nearest free position within 0.5 d_view of `p` (METHOD.md §1.7): along the normal first,
// then sideways, in steps of 0.1 d_view, inside the camera height range [z_lo, z_hi].
std::optional<Vec3> nearest_free(const Vec3& p, const GlobalViewPlan& plan,
                                 const ViewPlanOptions& options, double d_view, double z_lo,
                                 double z_hi) {
  const std::array<Vec3, 6> dirs{plan.normal,  -plan.normal, plan.axis_u,
                                 -plan.axis_u, plan.axis_w,  -plan.axis_w};
  constexpr int kSteps = 5;
  for (int s = 1; s <= kSteps; ++s) {
    for (const Vec3& dir : dirs) {
      const Vec3 c = p + dir * (0.5 * d_view * s / kSteps);
      if (c.z() >= z_lo && c.z() <= z_hi && options.is_free(c)) return c;
    }
  }
  return std::nullopt;
}

// The view of `views` within kSamePoseM of `pose` with its heading, if any (a linear scan: a
// plan has at most a few thousand views and is made once per ROI).
std::optional<std::size_t> same_view(const std::vector<PlannedView>& views, const ViewPose& pose) {
  constexpr double kSameYaw = 1e-6;  // rad
  for (std::size_t i = 0; i < views.size(); ++i) {
    const ViewPose& q = views[i].pose;
    if ((q.position - pose.position).norm() < kSamePoseM &&
        std::abs(wrap_angle(q.yaw - pose.yaw)) < kSameYaw) {
      return i;
    }
  }
  return std::nullopt;
}

}  // namespace

PoseSequence GlobalViewPlan::poses() const {
  PoseSequence out;
  out.reserve(views.size());
  for (const auto& v : views) out.push_back(v.pose);
  return out;
}

GlobalViewPlan plan_global_views(const Polygon& roi, const CameraModel& camera,
                                 const PlatformLimits& platform, const ViewPlanOptions& options) {
  platform.validate();
  require_finite(options.floor_z, "view plan floor_z");
  const double d = camera.d_view();
  GlobalViewPlan plan;
  plan.normal_source = orient_normal(roi, options, d, plan.normal);
  const Vec3& n = plan.normal;
  const Vec3 up = Vec3::UnitZ();
  constexpr double kParallel = 1e-6;
  if (up.cross(n).norm() < kParallel) {  // floor or ceiling: u = world x
    plan.axis_u = (Vec3::UnitX() - Vec3::UnitX().dot(n) * n).normalized();
  } else {
    plan.axis_u = up.cross(n).normalized();
  }
  plan.axis_w = n.cross(plan.axis_u);
  const double width = camera.footprint_width(d);
  const double height = camera.footprint_height(d);
  plan.spacing_u = width * (1.0 - camera.gamma_h());
  plan.spacing_w = height * (1.0 - camera.gamma_v());

  const std::vector<Vec3> targets = grid_targets(roi, plan);

  const bool horizontal = std::hypot(n.x(), n.y()) < kParallel;
  const double yaw =
      horizontal ? std::atan2(plan.axis_u.y(), plan.axis_u.x()) : std::atan2(-n.y(), -n.x());
  const bool ground = platform.kind == PlatformKind::kGround;
  const double z_lo = ground ? options.floor_z + platform.camera_z_min : -INFINITY;
  const double z_hi = ground ? options.floor_z + platform.camera_z_max : INFINITY;
  double lost_sum = 0.0;
  std::size_t posed = 0;  // grid points with a pose, merged ones included
  for (const Vec3& g : targets) {
    PlannedView view;
    view.target = g;
    view.pose.yaw = yaw;
    Vec3 p = g + n * d;
    if (p.z() < z_lo || p.z() > z_hi) {
      p.z() = std::clamp(p.z(), z_lo, z_hi);
      view.clamped = true;
    }
    if (options.is_free && !options.is_free(p)) {
      const auto freed = nearest_free(p, plan, options, d, z_lo, z_hi);
      if (!freed) {
        plan.dropped.push_back(g);
        continue;
      }
      p = *freed;
      view.moved = true;
    }
    view.pose.position = p;
    if (view.clamped || view.moved) {
      view.lost_coverage = lost_coverage(p, g, plan, width, height, d);
    }
    plan.clamped_count += view.clamped ? 1 : 0;
    lost_sum += view.lost_coverage;
    ++posed;
    // A pose clamping or moving made equal to an earlier one is that view: it stands for both
    // grid points, and their mean lost coverage.
    if (const auto same = same_view(plan.views, view.pose)) {
      PlannedView& into = plan.views[*same];
      const auto points = static_cast<double>(1 + into.merged.size());
      into.lost_coverage = (into.lost_coverage * points + view.lost_coverage) / (points + 1.0);
      into.merged.push_back(g);
      into.clamped = into.clamped || view.clamped;
      into.moved = into.moved || view.moved;
      ++plan.merged_count;
      continue;
    }
    plan.views.push_back(view);
  }
  plan.lost_coverage = posed == 0 ? 0.0 : lost_sum / static_cast<double>(posed);
  return plan;
}

Vec3 viewing_direction(const Polygon& roi, const PoseSequence& plan) {
  if (plan.empty()) {
    throw std::invalid_argument("viewing_direction needs a non-empty view plan, got none");
  }
  double side = 0.0;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    require_finite(plan[i].position, "view plan pose " + std::to_string(i));
    side += (plan[i].position - roi.centroid()).dot(roi.normal());
  }
  return side >= 0.0 ? Vec3(-roi.normal()) : Vec3(roi.normal());
}

}  // namespace adit::core
