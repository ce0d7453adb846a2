#include "adit/core/polygon.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>
#include <string>

namespace adit::core {
namespace {

// Orientation sign of the 2D triangle (a, b, c).
double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p,
                double eps) {
  return std::abs(orient(a, b, p)) <= eps && p.x() >= std::min(a.x(), b.x()) - eps &&
         p.x() <= std::max(a.x(), b.x()) + eps && p.y() >= std::min(a.y(), b.y()) - eps &&
         p.y() <= std::max(a.y(), b.y()) + eps;
}

bool segments_intersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c, const Eigen::Vector2d& d, double eps) {
  const double o1 = orient(a, b, c);
  const double o2 = orient(a, b, d);
  const double o3 = orient(c, d, a);
  const double o4 = orient(c, d, b);
  if (((o1 > eps && o2 < -eps) || (o1 < -eps && o2 > eps)) &&
      ((o3 > eps && o4 < -eps) || (o3 < -eps && o4 > eps))) {
    return true;
  }
  return on_segment(a, b, c, eps) || on_segment(a, b, d, eps) || on_segment(c, d, a, eps) ||
         on_segment(c, d, b, eps);
}

}  // namespace

Polygon::Polygon(std::vector<Vec3> vertices, double planarity_tolerance)
    : vertices_(std::move(vertices)) {
  const std::size_t n = vertices_.size();
  if (n < 3) {
    throw std::invalid_argument("polygon needs at least 3 vertices, got " + std::to_string(n));
  }
  require_finite(planarity_tolerance, "planarity_tolerance");
  if (planarity_tolerance < 0.0) {
    throw std::invalid_argument("planarity_tolerance must be >= 0");
  }
  for (std::size_t i = 0; i < n; ++i) {
    require_finite(vertices_[i], "polygon vertex " + std::to_string(i));
  }
  // Newell's method: robust normal of a (nearly) planar polygon.
  Vec3 newell = Vec3::Zero();
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& a = vertices_[i];
    const Vec3& b = vertices_[(i + 1) % n];
    newell.x() += (a.y() - b.y()) * (a.z() + b.z());
    newell.y() += (a.z() - b.z()) * (a.x() + b.x());
    newell.z() += (a.x() - b.x()) * (a.y() + b.y());
    mean += a;
  }
  mean /= static_cast<double>(n);
  // Plane for the in-plane tests: Newell's normal, or the least-variance direction when the
  // Newell sum cancels (a symmetric bow-tie), so that such input is reported as crossing.
  const double twice_area = newell.norm();
  Vec3 plane_normal;
  if (twice_area > 1e-9) {
    plane_normal = newell / twice_area;
  } else {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& v : vertices_) cov += (v - mean) * (v - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    plane_normal = es.eigenvectors().col(0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double off = std::abs(plane_normal.dot(vertices_[i] - mean));
    if (off > planarity_tolerance) {
      throw std::invalid_argument("polygon is not planar: vertex " + std::to_string(i) + " is " +
                                  std::to_string(off) + " m from the fitted plane (tolerance " +
                                  std::to_string(planarity_tolerance) + " m)");
    }
  }
  // In-plane 2D coordinates for the simplicity test and the centroid.
  const Vec3 ref = std::abs(plane_normal.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 u = ref.cross(plane_normal).normalized();
  const Vec3 w = plane_normal.cross(u);
  std::vector<Eigen::Vector2d> p(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = vertices_[i] - mean;
    p[i] = {d.dot(u), d.dot(w)};
  }
  double extent = 0.0;
  for (const auto& q : p) extent = std::max(extent, q.norm());
  const double eps = 1e-12 * std::max(1.0, extent * extent);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      if (adjacent) continue;
      if (segments_intersect(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n], eps)) {
        throw std::invalid_argument("polygon is self-intersecting: edge " + std::to_string(i) +
                                    " crosses edge " + std::to_string(j) +
                                    "; a region of interest must be a simple polygon");
      }
    }
  }
  if (twice_area < 1e-9) {
    throw std::invalid_argument(
        "polygon is degenerate (zero area: collinear or repeated vertices); a region of "
        "interest needs a non-zero area");
  }
  normal_ = plane_normal;
  area_ = 0.5 * twice_area;
  // Area centroid (shoelace in the plane).
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& s = p[i];
    const auto& t = p[(i + 1) % n];
    const double cr = s.x() * t.y() - t.x() * s.y();
    a2 += cr;
    c += (s + t) * cr;
  }
  c /= (3.0 * a2);
  centroid_ = mean + u * c.x() + w * c.y();
}

}  // namespace adit::core
