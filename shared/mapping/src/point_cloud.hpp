#pragma once

// PCL glue of the mapping library (private: no PCL type in a public header).

#include "adit/core/geometry.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

namespace adit::mapping::internal {

using core::Vec3;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/// Throws std::invalid_argument ("<what>: point i is not finite") on a NaN/infinite point.
void require_finite(std::span<const Vec3> points, std::string_view what);

/// Mean of the points (zero for none).
[[nodiscard]] Vec3 centroid(std::span<const Vec3> points);
[[nodiscard]] Vec3 centroid(const Cloud& cloud);

/// The points minus `centre`, as float.
[[nodiscard]] Cloud::Ptr to_cloud(std::span<const Vec3> points, const Vec3& centre);

/// Centroid per cubic voxel of edge `leaf_m` (grid anchored at `centre`), minus `centre`;
/// voxels in key order, so the result does not depend on hashing.
[[nodiscard]] Cloud::Ptr downsample(std::span<const Vec3> points, double leaf_m,
                                    const Vec3& centre);

/// Nearest-neighbour queries on a fixed point set (PCL KdTreeFLANN, exact search). Queries
/// are const and thread-safe once built.
class NearestPoints {
 public:
  /// Over `points` (double coordinates; centred internally).
  explicit NearestPoints(std::span<const Vec3> points);
  /// Over an already centred cloud (`centre` = the offset its coordinates were reduced by).
  explicit NearestPoints(const Cloud& cloud, const Vec3& centre = Vec3::Zero());

  /// Index and squared distance (m^2) of the nearest point to `q`; requires a non-empty set.
  [[nodiscard]] std::pair<std::size_t, double> nearest(const Vec3& q) const;
  /// Squared distance to the nearest point, m^2.
  [[nodiscard]] double nearest_squared(const Vec3& q) const { return nearest(q).second; }
  /// Up to `k` nearest points to `q` (original coordinates), nearest first.
  [[nodiscard]] std::vector<Vec3> k_nearest(const Vec3& q, int k) const;
  /// Point `i` (original coordinates).
  [[nodiscard]] Vec3 point(std::size_t i) const;
  /// Number of points.
  [[nodiscard]] std::size_t size() const { return cloud_->size(); }

 private:
  Cloud::Ptr cloud_;
  Vec3 centre_;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree_;
};

}  // namespace adit::mapping::internal
