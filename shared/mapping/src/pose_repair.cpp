#include "adit/mapping/pose_repair.hpp"

#include "voxel_grid.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace adit::mapping {
namespace {

// Candidate displacements in the order update_plan tries them: along +-normal by distance,
// then every other offset (sideways, possibly with a normal part) by distance.
std::vector<Vec3> candidate_offsets(const Vec3& n, double step, double max) {
  const Vec3 ref = std::abs(n.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 u = ref.cross(n).normalized();
  const Vec3 w = n.cross(u);
  const int k_max = static_cast<int>(std::floor(max / step + 1e-9));
  std::vector<Vec3> along;
  for (int k = 1; k <= k_max; ++k) {
    along.push_back(n * (k * step));
    along.push_back(-n * (k * step));
  }
  std::vector<Vec3> sideways;
  for (int k = 1; k <= k_max; ++k) {
    const double rho = k * step;
    const int count = std::max(8, static_cast<int>(std::ceil(2 * std::numbers::pi * rho / step)));
    for (int j = 0; j < count; ++j) {
      const double a = 2 * std::numbers::pi * j / count;
      const Vec3 side = (u * std::cos(a) + w * std::sin(a)) * rho;
      for (int t = -k_max; t <= k_max; ++t) {
        const Vec3 offset = side + n * (t * step);
        if (offset.norm() <= max + 1e-9) sideways.push_back(offset);
      }
    }
  }
  std::stable_sort(sideways.begin(), sideways.end(),
                   [](const Vec3& a, const Vec3& b) { return a.norm() < b.norm(); });
  along.insert(along.end(), sideways.begin(), sideways.end());
  return along;
}

}  // namespace

std::string_view to_string(PoseFix fix) {
  switch (fix) {
    case PoseFix::kUnchanged: return "unchanged";
    case PoseFix::kMoved: return "moved";
    case PoseFix::kDropped: return "dropped";
  }
  return "unknown";
}

bool pose_valid(const core::ViewPose& pose, const CollisionChecker& checker) {
  if (!pose.position.allFinite() || !std::isfinite(pose.yaw)) return false;
  if (checker.platform().kind == core::PlatformKind::kAerial) return checker.is_free(pose.position);
  const internal::VoxelGrid& grid = checker.grid();
  return !grid.blocked(grid.index_of(pose.position)) && checker.snap(pose.position).has_value();
}

RepairResult update_plan(const core::PoseSequence& poses, const Vec3& normal, double d_view_m,
                         const CollisionChecker& checker) {
  if (!normal.allFinite() || normal.norm() < 1e-9) {
    throw std::invalid_argument("update_plan: normal must be finite and non-zero");
  }
  if (!std::isfinite(d_view_m) || d_view_m <= 0.0) {
    throw std::invalid_argument("update_plan: d_view_m must be finite and > 0");
  }
  for (const core::ViewPose& p : poses) {
    core::require_finite(p.position, "update_plan pose position");
    core::require_finite(p.yaw, "update_plan pose yaw");
  }
  const double max = 0.5 * d_view_m;
  const std::vector<Vec3> offsets = candidate_offsets(normal.normalized(), checker.step(), max);
  RepairResult out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RepairedPose r;
    r.index = i;
    r.pose = poses[i];
    if (!pose_valid(poses[i], checker)) {
      r.fix = PoseFix::kDropped;
      r.reason = "in collision and no free position within " + std::to_string(max) + " m";
      for (const Vec3& o : offsets) {
        core::ViewPose moved = poses[i];
        moved.position += o;
        if (pose_valid(moved, checker)) {
          r.fix = PoseFix::kMoved;
          r.pose = moved;
          r.moved_m = o.norm();
          r.reason.clear();
          break;
        }
      }
    }
    if (r.fix == PoseFix::kMoved) ++out.moved;
    if (r.fix == PoseFix::kDropped) {
      ++out.dropped;
    } else {
      out.poses.push_back(r.pose);
    }
    out.details.push_back(std::move(r));
  }
  return out;
}

}  // namespace adit::mapping
