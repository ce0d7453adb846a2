#include "point_cloud.hpp"

#include <cmath>
#include <limits>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

namespace adit::mapping::internal {

void require_finite(std::span<const Vec3> points, std::string_view what) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument(std::string(what) + ": point " + std::to_string(i) +
                                  " is not finite (NaN or infinite coordinate)");
    }
  }
}

Vec3 centroid(std::span<const Vec3> points) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : points) sum += p;
  return points.empty() ? sum : Vec3(sum / static_cast<double>(points.size()));
}

Vec3 centroid(const Cloud& cloud) {
  Vec3 sum = Vec3::Zero();
  for (const auto& p : cloud) sum += Vec3(p.x, p.y, p.z);
  return cloud.empty() ? sum : Vec3(sum / static_cast<double>(cloud.size()));
}

Cloud::Ptr to_cloud(std::span<const Vec3> points, const Vec3& centre) {
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 q = p - centre;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()),
                                   static_cast<float>(q.z())));
  }
  return cloud;
}

Cloud::Ptr downsample(std::span<const Vec3> points, double leaf_m, const Vec3& centre) {
  struct Sum {
    Vec3 sum{Vec3::Zero()};
    std::size_t n{0};
  };
  std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, Sum> voxels;
  for (const Vec3& p : points) {
    const Vec3 q = (p - centre) / leaf_m;
    Sum& s = voxels[{static_cast<std::int64_t>(std::floor(q.x())),
                     static_cast<std::int64_t>(std::floor(q.y())),
                     static_cast<std::int64_t>(std::floor(q.z()))}];
    s.sum += p - centre;
    ++s.n;
  }
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(voxels.size());
  for (const auto& [key, s] : voxels) {
    const Vec3 c = s.sum / static_cast<double>(s.n);
    cloud->push_back(pcl::PointXYZ(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                   static_cast<float>(c.z())));
  }
  return cloud;
}

NearestPoints::NearestPoints(std::span<const Vec3> points)
    : cloud_(to_cloud(points, centroid(points))), centre_(centroid(points)) {
  if (!cloud_->empty()) tree_.setInputCloud(cloud_);
}

NearestPoints::NearestPoints(const Cloud& cloud, const Vec3& centre)
    : cloud_(std::make_shared<Cloud>(cloud)), centre_(centre) {
  if (!cloud_->empty()) tree_.setInputCloud(cloud_);
}

std::pair<std::size_t, double> NearestPoints::nearest(const Vec3& q) const {
  const Vec3 c = q - centre_;
  const pcl::PointXYZ p(static_cast<float>(c.x()), static_cast<float>(c.y()),
                        static_cast<float>(c.z()));
  pcl::Indices index(1);
  std::vector<float> d2(1);
  if (cloud_->empty() || tree_.nearestKSearch(p, 1, index, d2) < 1) {
    return {0, std::numeric_limits<double>::infinity()};
  }
  const auto& n = (*cloud_)[static_cast<std::size_t>(index[0])];
  return {static_cast<std::size_t>(index[0]), (Vec3(n.x, n.y, n.z) - c).squaredNorm()};
}

std::vector<Vec3> NearestPoints::k_nearest(const Vec3& q, int k) const {
  std::vector<Vec3> out;
  if (cloud_->empty() || k < 1) return out;
  const Vec3 c = q - centre_;
  const pcl::PointXYZ p(static_cast<float>(c.x()), static_cast<float>(c.y()),
                        static_cast<float>(c.z()));
  pcl::Indices index(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  const int n = tree_.nearestKSearch(p, k, index, d2);
  for (int i = 0; i < n; ++i) out.push_back(point(static_cast<std::size_t>(index[i])));
  return out;
}

Vec3 NearestPoints::point(std::size_t i) const {
  const auto& p = (*cloud_)[i];
  return Vec3(p.x, p.y, p.z) + centre_;
}

}  // namespace adit::mapping::internal
