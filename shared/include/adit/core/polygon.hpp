#pragma once

#include "adit/core/geometry.hpp"

#include <vector>

namespace adit::core {

/// A region of interest: a simple, planar polygon in 3D (world frame, metres).
///
/// Invariants, checked by the constructor (std::invalid_argument otherwise): at least three
/// vertices, all finite, non-degenerate area, every vertex within `planarity_tolerance` of
/// the best-fit plane, and no two non-adjacent edges intersecting. Immutable; thread-safe.
class Polygon {
 public:
  /// Default planarity tolerance, metres.
  static constexpr double kDefaultPlanarityTolerance = 0.05;

  /// Builds and validates the polygon; throws std::invalid_argument naming the problem.
  explicit Polygon(std::vector<Vec3> vertices,
                   double planarity_tolerance = kDefaultPlanarityTolerance);

  /// Vertices in the order given.
  [[nodiscard]] const std::vector<Vec3>& vertices() const { return vertices_; }
  /// Unit normal by Newell's method; its sign follows the vertex order (right-hand rule).
  [[nodiscard]] const Vec3& normal() const { return normal_; }
  /// Area-weighted centroid, metres.
  [[nodiscard]] const Vec3& centroid() const { return centroid_; }
  /// Enclosed area, square metres.
  [[nodiscard]] double area() const { return area_; }

 private:
  std::vector<Vec3> vertices_;
  Vec3 normal_;
  Vec3 centroid_;
  double area_{0.0};
};

}  // namespace adit::core
