#include "adit/mapping/map_change.hpp"

#include "adit/mapping/registration.hpp"
#include "point_cloud.hpp"

#include <octomap/OcTree.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace adit::mapping {
namespace {

// Neighbours of a point's surface normal (PCA): enough for a plane through a sparse patch.
constexpr int kNormalNeighbours = 12;

using Key = octomap::OcTreeKey;

std::uint64_t pack(const Key& k) {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}

Key unpack(std::uint64_t v) {
  return Key(static_cast<octomap::key_type>(v & 0xFFFF),
             static_cast<octomap::key_type>((v >> 16) & 0xFFFF),
             static_cast<octomap::key_type>((v >> 32) & 0xFFFF));
}

// Sum of the displacements of the changed points in one voxel of the grid of `before`.
struct Cell {
  Vec3 displacement{Vec3::Zero()};
  double distance{0.0};
  std::size_t points{0};
};
using Cells = std::map<std::uint64_t, Cell>;  // ordered: deterministic clustering

Vec3 normal_at(const internal::NearestPoints& own, const Vec3& p) {
  const std::vector<Vec3> nb = own.k_nearest(p, kNormalNeighbours);
  if (nb.size() < 3) return Vec3::Zero();
  Vec3 mean = Vec3::Zero();
  for (const Vec3& q : nb) mean += q;
  mean /= static_cast<double>(nb.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& q : nb) cov += (q - mean) * (q - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  return solver.eigenvectors().col(0);  // smallest eigenvalue: across the surface
}

// Displacement from the surface point `p` (changed) to the other surface: along the normal
// (either way) to the first voxel occupied in `other_occupied`, else to the nearest point.
Vec3 displacement_at(const Vec3& p, const internal::NearestPoints& own,
                     const internal::NearestPoints& other, double res, double max_m,
                     const auto& other_occupied) {
  const Vec3 n = normal_at(own, p);
  if (n.squaredNorm() > 0.5) {
    const double step = res / 2.0;
    for (double s = step; s <= max_m; s += step) {
      if (other_occupied(p + s * n)) return s * n;
      if (other_occupied(p - s * n)) return -s * n;
    }
  }
  return other.point(other.nearest(p).first) - p;
}

void cluster(const Cells& cells, ChangeKind kind, int reach, double res, double min_area,
             const octomap::OcTree& grid, std::vector<ChangedRegion>& out) {
  std::map<std::uint64_t, const Cell*> left;
  for (const auto& [k, c] : cells) left.emplace(k, &c);
  std::vector<std::uint64_t> stack;
  while (!left.empty()) {
    stack.assign(1, left.begin()->first);
    left.erase(left.begin());
    ChangedRegion region;
    region.kind = kind;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    Vec3 displacement = Vec3::Zero();
    double distance = 0.0;
    std::size_t points = 0;
    while (!stack.empty()) {
      const std::uint64_t key = stack.back();
      stack.pop_back();
      const Cell& cell = cells.at(key);
      ++region.voxels;
      displacement += cell.displacement;
      distance += cell.distance;
      points += cell.points;
      const Key k = unpack(key);
      const octomap::point3d c = grid.keyToCoord(k);
      lo = lo.cwiseMin(Vec3(c.x(), c.y(), c.z()));
      hi = hi.cwiseMax(Vec3(c.x(), c.y(), c.z()));
      for (int dz = -reach; dz <= reach; ++dz) {
        for (int dy = -reach; dy <= reach; ++dy) {
          for (int dx = -reach; dx <= reach; ++dx) {
            const Key n(static_cast<octomap::key_type>(k[0] + dx),
                        static_cast<octomap::key_type>(k[1] + dy),
                        static_cast<octomap::key_type>(k[2] + dz));
            const auto it = left.find(pack(n));
            if (it == left.end()) continue;
            stack.push_back(it->first);
            left.erase(it);
          }
        }
      }
    }
    region.area_m2 = static_cast<double>(region.voxels) * res * res;
    if (region.area_m2 < min_area) continue;
    region.box = Box{lo - Vec3::Constant(res / 2), hi + Vec3::Constant(res / 2)};
    region.displacement_m = distance / static_cast<double>(points);
    const double norm = displacement.norm();
    region.direction = norm > 0.0 ? Vec3(displacement / norm) : Vec3::Zero();
    region.volume_m3 = region.area_m2 * region.displacement_m;
    out.push_back(region);
  }
}

}  // namespace

double ChangeOptions::tolerance_for(double resolution_m) const {
  return tolerance_m > 0.0 ? tolerance_m : resolution_m * std::sqrt(3.0) + 3.0 * sensor_sigma_m;
}

void ChangeOptions::validate() const {
  const auto check = [](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0.0)) {
      throw std::invalid_argument(std::string("ChangeOptions: ") + name +
                                  " must be finite and >= 0");
    }
  };
  check(sensor_sigma_m, "sensor_sigma_m");
  check(tolerance_m, "tolerance_m (0: derived)");
  check(cluster_gap_m, "cluster_gap_m (0: 2 resolutions)");
  check(min_region_area_m2, "min_region_area_m2");
  check(max_displacement_m, "max_displacement_m");
}

std::string ChangedRegion::describe() const {
  int axis = 0;
  direction.cwiseAbs().maxCoeff(&axis);
  const char* sign = direction[axis] < 0.0 ? "-" : "+";
  const char* names[] = {"x", "y", "z"};
  char text[160];
  std::snprintf(text, sizeof text, "%.1f m^2 moved %.1f m %s (towards %s%s)", area_m2,
                displacement_m,
                kind == ChangeKind::kBecameFree ? "back, into the rock" : "out, into the opening",
                sign, names[axis]);
  return text;
}

MapChange compare_maps(const OccupancyMap& before, const OccupancyMap& after,
                       const core::RigidTransform& after_to_before, const ChangeOptions& options) {
  if (std::abs(before.resolution() - after.resolution()) > 1e-9) {
    throw std::invalid_argument("compare_maps: resolutions differ (" +
                                std::to_string(before.resolution()) + " m vs " +
                                std::to_string(after.resolution()) + " m); accepted: equal");
  }
  options.validate();
  if (!after_to_before.rotation.allFinite() || !after_to_before.translation.allFinite()) {
    throw std::invalid_argument("compare_maps: the transform after -> before is not finite");
  }
  const double res = before.resolution();
  MapChange change;
  change.tolerance_m = options.tolerance_for(res);
  const double tol2 = change.tolerance_m * change.tolerance_m;

  const std::vector<Vec3> old_surface = occupied_centres(before);
  std::vector<Vec3> new_surface = occupied_centres(after);
  for (Vec3& p : new_surface) p = after_to_before.apply(p);
  if (old_surface.empty() || new_surface.empty()) return change;
  const internal::NearestPoints old_tree(old_surface);
  const internal::NearestPoints new_tree(new_surface);
  const core::RigidTransform to_after{
      after_to_before.rotation.transpose(),
      -(after_to_before.rotation.transpose() * after_to_before.translation)};
  const auto occupied_before = [&](const Vec3& p) { return before.is_occupied(p); };
  const auto occupied_after = [&](const Vec3& p) { return after.is_occupied(to_after.apply(p)); };

  const octomap::OcTree& grid = before.tree();
  Cells appeared;
  for (const Vec3& p : new_surface) {
    if (old_tree.nearest_squared(p) <= tol2 || !before.is_free(p)) continue;
    ++change.became_occupied;
    // From the old surface to p: the opposite of p's way to the old surface.
    const Vec3 d =
        -displacement_at(p, new_tree, old_tree, res, options.max_displacement_m, occupied_before);
    Cell& c = appeared[pack(grid.coordToKey(p.x(), p.y(), p.z()))];
    c.displacement += d;
    c.distance += d.norm();
    ++c.points;
  }
  Cells vanished;
  for (const Vec3& p : old_surface) {
    if (new_tree.nearest_squared(p) <= tol2 || !after.is_free(to_after.apply(p))) continue;
    ++change.became_free;
    const Vec3 d =
        displacement_at(p, old_tree, new_tree, res, options.max_displacement_m, occupied_after);
    Cell& c = vanished[pack(grid.coordToKey(p.x(), p.y(), p.z()))];
    c.displacement += d;
    c.distance += d.norm();
    ++c.points;
  }
  const double gap = options.cluster_gap_m > 0.0 ? options.cluster_gap_m : 2.0 * res;
  const int reach = std::max(1, static_cast<int>(std::ceil(gap / res - 1e-9)));
  cluster(appeared, ChangeKind::kBecameOccupied, reach, res, options.min_region_area_m2, grid,
          change.regions);
  cluster(vanished, ChangeKind::kBecameFree, reach, res, options.min_region_area_m2, grid,
          change.regions);
  std::stable_sort(
      change.regions.begin(), change.regions.end(),
      [](const ChangedRegion& a, const ChangedRegion& b) { return a.area_m2 > b.area_m2; });
  return change;
}

}  // namespace adit::mapping
